"""The controller at the user's period: the same laws at 1, 2, 4 and 5 ms (plant 1 ms).

Every discrete law is discretised exactly at ``controller.period`` (filters, task gains, impedance, fades) and the ZMP lag rho
follows the period (the robot model's table), so stepping in place keeps its ZMP in the support and its DCM error
within 1.5x of the 2 ms figure at every period, and the cart is pushed along its plan at the authors' 5 ms.
"""

import numpy as np
import pytest

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.robot import load_robot_model
from lomanip.systems.hand_impedance import impedance_transition

pytestmark = pytest.mark.slow


def tick_to_tick_ripple(log) -> float:
    """RMS of half the measured ZMP's change from one controller tick to the next, after the first second [m]: a
    loop ringing at its sampling rate flips the ZMP's sign every tick."""
    d = 0.5 * np.diff(log["est.zmp"], axis=0)[log.time[1:] > 1.0]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


@pytest.mark.parametrize("dt", [0.005, 0.004, 0.001])
def test_stepping_in_place_behaves_the_same_at_every_period(scenario_run, dt):
    log2, m2 = scenario_run("step_in_place")
    log, m = scenario_run("step_in_place", f"controller.period={dt}")
    assert not m["fell"]
    assert log.time[-1] >= 20.0 - 1e-9
    assert m["zmp_in_support_ratio"] >= 0.99
    assert m["dcm_error_rms"] <= 1.5 * m2["dcm_error_rms"]
    assert m["max_base_tilt_deg"] <= 5.0
    assert m["foot_slip_m"] <= 0.01
    # no ringing at the sampling rate: the tick-to-tick ripple stays within 2x of the 2 ms loop's
    assert tick_to_tick_ripple(log) <= 2.0 * tick_to_tick_ripple(log2)


def test_cart_pushing_at_the_authors_5ms(scenario_run):
    _, m = scenario_run("cart_pushing", "controller.period=0.005")
    assert not m["fell"], m["fall_reason"]
    assert m["object_final_error_m"] <= 0.05
    assert m["max_base_tilt_deg"] <= 5.0
    assert m["object_max_tilt_deg"] <= 5.0
    assert m["zmp_in_support_ratio"] >= 0.99


def test_the_zmp_lag_follows_the_period():
    """st.zmp_lag_rho 0 (the default) is the robot model's rho at controller.period, interpolated between identified
    periods."""
    model = load_robot_model("jvrc1")
    table = {p.period: p.rho for p in model.zmp_lag}
    assert set(table) >= {0.001, 0.002, 0.004, 0.005}
    for period, rho in table.items():
        assert model.zmp_lag_rho(period) == rho
    assert min(table[0.002], table[0.004]) < model.zmp_lag_rho(0.003) < max(table[0.002], table[0.004])
    from lomanip.resolve import resolve

    cfg = load_scenario(resolve_scenario_path("stand"))
    cfg.controller.period = 0.004
    assert resolve(cfg).st.zmp_lag_rho == table[0.004]


def test_a_robot_model_without_a_zmp_lag_table_needs_st_zmp_lag_rho(monkeypatch):
    import dataclasses

    from lomanip.config import ConfigError
    from lomanip import resolve as resolution

    model = dataclasses.replace(load_robot_model("jvrc1"), zmp_lag=[])
    monkeypatch.setattr(resolution, "scenario_robot", lambda cfg: model)
    cfg = load_scenario(resolve_scenario_path("stand"))
    with pytest.raises(ConfigError, match=r"st\.zmp_lag_rho: must be set .* has no zmp_lag table"):
        resolution.resolve(cfg)
    cfg.st.zmp_lag_rho = 250.0  # given: kept, whatever the model
    assert resolution.resolve(cfg).st.zmp_lag_rho == 250.0


@pytest.mark.parametrize("dt", [0.001, 0.002, 0.005])
def test_hand_impedance_transition_is_exact_at_every_period(dt):
    """Stepping the discretised impedance for 0.1 s gives the continuous step response at any period."""
    import scipy.signal

    from lomanip.config import HandImpedanceConfig

    cfg = HandImpedanceConfig()
    Ad, Bd = impedance_transition(cfg, dt)
    j = 3  # linear x
    M, D, K, Kf = cfg.mass[j], cfg.damper[j], cfg.spring[j], cfg.wrench_gain[j]
    x = np.zeros(2)
    n = int(round(0.1 / dt))
    for _ in range(n):
        x = Ad[j] @ x + Bd[j] * 1.0
    _, y = scipy.signal.step(scipy.signal.lti([Kf], [M, D, K]), T=[0.0, n * dt])
    assert x[0] == pytest.approx(y[-1], rel=1e-9)
