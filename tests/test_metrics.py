"""Metrics computed from a log alone: force_error_response on a synthetic log with known window means."""

import numpy as np
import pytest

from lomanip.logs import Log
from lomanip.metrics import force_error_response


def synthetic_log():
    t = np.arange(0.0, 2.0, 0.002)
    inside = (t >= 0.5) & (t < 1.5)

    def channel(value_inside, value_outside=9.0):
        x = np.where(inside, value_inside, value_outside)
        return np.stack([x, np.zeros_like(x)], axis=1)

    ch = {
        "st.gamma_error": channel(-0.010),
        "st.gamma_error_low": channel(-0.008),
        "st.dcm_error": channel(-0.013),
        "st.zmp_command": channel(0.100 - 0.015),
        "pg.zmp": channel(0.100, 0.0),
        "est.zmp": channel(0.100 - 0.021),
        "est.dcm": channel(0.200 - 0.012),
        "pg.dcm": channel(0.200, 0.0),
    }
    return Log(time=t, channels=ch)


def test_force_error_response_means_over_the_window_only():
    r = force_error_response(synthetic_log(), 0.5, 1.5)
    assert r["gamma_bar"] == pytest.approx(-0.010)
    assert r["gamma_bar_low"] == pytest.approx(-0.008)
    assert r["dcm_error_st"] == pytest.approx(-0.013)
    assert r["dcm_error_pg"] == pytest.approx(-0.012)
    assert r["zmp_command_error"] == pytest.approx(-0.015)
    assert r["zmp_error"] == pytest.approx(-0.021)
    assert r["zmp_overshoot"] == pytest.approx(1.4)
    assert r["dcm_per_gamma"] == pytest.approx(1.3)


def test_force_error_response_of_an_empty_window_is_empty():
    assert force_error_response(synthetic_log(), 5.0, 6.0) == {}


def test_plausible_metrics_nulls_what_no_run_measures_and_keeps_the_rest():
    """A diverged run's metrics: a non-finite number or one beyond its unit's bound (read from its name) is null;
    a plausible one, booleans and strings stay as they are, nested windows too."""
    from lomanip.metrics import plausible_metrics

    weight = 600.0  # N: bounds 100 m, 360 deg, 60 kN, 3600 s, ratios 1000
    m = {"fell": True, "fall_reason": "diverged", "fall_time": 0.03, "peak_torque_joint": "R_KNEE",
         "final_base_error_m": 1.0e12, "com_drift_m": 0.02, "dcm_error_rms": 150.0, "zmp_error_rms": 0.01,
         "max_base_tilt_deg": 400.0, "object_max_tilt_deg": 12.0, "hand_force_err_rms": 7.0e4,
         "push_mean": 30.0, "zmp_overshoot": 2.0e3, "qp_saturated_ratio": 0.5, "sim_time": float("nan"),
         "wall_time": 9000.0, "com_sway_y_amp": {"walk": 5.0e3, "stand": 0.01},
         "regions": {"floor": {"friction": 0.1, "normal_force": float("inf"), "duration": 1.0}}}
    out = plausible_metrics(m, weight)
    assert out == {"fell": True, "fall_reason": "diverged", "fall_time": 0.03, "peak_torque_joint": "R_KNEE",
                   "final_base_error_m": None, "com_drift_m": 0.02, "dcm_error_rms": None, "zmp_error_rms": 0.01,
                   "max_base_tilt_deg": None, "object_max_tilt_deg": 12.0, "hand_force_err_rms": None,
                   "push_mean": 30.0, "zmp_overshoot": None, "qp_saturated_ratio": 0.5, "sim_time": None,
                   "wall_time": 9000.0, "com_sway_y_amp": {"walk": None, "stand": 0.01},
                   "regions": {"floor": {"friction": 0.1, "normal_force": None, "duration": 1.0}}}


def _standing_log(rows: int = 10) -> Log:
    """A log of a robot standing still: base at 0.7 m, 300 N on each foot, 10 N in each hand."""
    t = np.arange(rows) * 0.002
    hands = np.tile(np.r_[0.3, 0.2, 1.0, 0, 0, 0, 0, 0, -10.0, 0.3, -0.2, 1.0, 0, 0, 0, 0, 0, -10.0], (rows, 1))
    return Log(time=t, channels={"est.base_pose": np.tile([0.0, 0.0, 0.7, 0, 0, 0], (rows, 1)),
                                 "est.foot_forces": np.full((rows, 2), 300.0), "est.hand_wrenches": hands,
                                 "st.zmp_command": np.zeros((rows, 2))})


@pytest.mark.parametrize("channel, row, column, value, what", [
    ("st.zmp_command", 6, 1, float("nan"), "st.zmp_command not finite"),
    ("est.base_pose", 4, 0, 1.5e3, "est.base_pose beyond 1000 m"),
    ("est.foot_forces", 7, 0, 6.1e4, "est.foot_forces beyond 100 x the robot's weight (60000 N)"),
    ("est.hand_wrenches", 3, 16, -6.1e4, "a hand force (est.hand_wrenches) beyond 100 x"),
])
def test_first_implausible_row_finds_the_first_row_no_humanoid_reaches(channel, row, column, value, what):
    from lomanip.metrics import first_implausible_row

    log = _standing_log()
    assert first_implausible_row(log, 600.0) is None
    log.channels[channel][row:, column] = value
    log.channels["est.foot_forces"][8, 1] = 7.0e4  # a later implausible row does not count
    found, text = first_implausible_row(log, 600.0)
    assert found == row and what in text and f"t = {0.002 * row:.3f} s" in text


@pytest.mark.slow
def test_every_number_a_run_reports_is_declared_by_what_computes_it():
    """The numbers at the top level of metrics.json are the ones lomanip.metrics and the object kind declare (what a
    study may collect), for a run with a force-phase window and for one with an object of a kind with metrics of its
    own; and the declared ones a run of its kind always has are there."""
    from lomanip.config import load_scenario, resolve_scenario_path
    from lomanip.metrics import OBJECT_METRICS, PHASE_METRICS, RUN_METRICS
    from lomanip.objects.registry import KINDS
    from lomanip.overrides import apply_overrides
    from lomanip.resolve import resolve
    from lomanip.runner import run_scenario

    def numbers(name, *sets):
        cfg = resolve(apply_overrides(load_scenario(resolve_scenario_path(name)), ["duration=1.0", *sets]))
        m = run_scenario(cfg)[1]
        return {k for k, v in m.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}

    stand = numbers("stand", "analysis.force_phases=[{name: w, start: 0.2, end: 0.8}]")
    assert stand == (set(RUN_METRICS) - {"fall_time"}) | set(PHASE_METRICS)  # fall_time: null when standing
    bobbin = numbers("bobbin_rolling")
    own = set(KINDS["bobbin"].metric_names)
    assert bobbin <= set(RUN_METRICS) | set(OBJECT_METRICS) | own, bobbin
    assert set(OBJECT_METRICS) | {"rim_slip_straight_m"} <= bobbin
