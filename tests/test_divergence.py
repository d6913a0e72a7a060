"""A simulation that blows up is reported as such, not as a fall: the G1 carrying carry_box's box with its stiff grasp
(10 kN/m on wrists of a few hundred grams) diverges within 0.05 s. The run exits 4 ("diverged"), metrics.json says
``diverged`` with fall_reason 'diverged', the log ends before the first implausible value with every array finite,
and no metric is beyond what a humanoid's run can measure (null instead). A normal run is not flagged, and a failure
amid a sane state is still a bug (exit 1)."""

import json
import math

import numpy as np
import pytest

import lomanip.diagram.closed_loop as closed_loop
from lomanip.cli import EXIT_DIVERGED, main
from lomanip.diagram import BlockSpec, build_closed_loop
from lomanip.logs import Log
from lomanip.metrics import FORCE_MAX_WEIGHTS
from lomanip.resolve import load_resolved
from lomanip.systems.block import Block

DIVERGING = ["run", "carry_box", "--set", "robot.name=g1", "--duration", "0.3", "--quiet"]
DURATION = 0.3  # s
G1_WEIGHT = 33.34 * 9.81  # N: models/g1.yaml's URDF mass
# what a humanoid's run can measure: every distance, drift, slip or error within 100 m, every angle within a turn,
# every force within 100 x the robot's weight, every time within the run, every ratio of a share in [0, 1]
DISTANCE_MAX, ANGLE_MAX = 100.0, 360.0


def _no_nan(text: str):
    return json.loads(text, parse_constant=lambda c: pytest.fail(f"metrics.json holds {c}"))


def _numbers(metrics: dict, prefix: str = ""):
    """(dotted name, value) of every number in ``metrics``, nested windows too."""
    for name, value in metrics.items():
        if isinstance(value, dict):
            yield from _numbers(value, f"{prefix}{name}.")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            yield prefix + name, value


def assert_plausible(metrics: dict, weight: float, duration: float) -> None:
    """Every metric is null or within the bounds above (by its unit, read from its name)."""
    for name, v in _numbers(metrics):
        leaf = name.rsplit(".", 1)[-1]
        assert math.isfinite(v), name
        assert abs(v) <= FORCE_MAX_WEIGHTS * weight, (name, v)
        if leaf.endswith("_deg"):
            assert abs(v) < ANGLE_MAX, (name, v)
        elif "force" in leaf:
            assert abs(v) < FORCE_MAX_WEIGHTS * weight, (name, v)
        elif leaf.endswith(("_m", "_rms", "_dev", "_amp")):
            assert abs(v) < DISTANCE_MAX, (name, v)
        elif leaf in ("fall_time", "sim_time", "start", "end"):
            assert 0.0 <= v <= duration + 1e-9, (name, v)
        elif leaf.endswith(("_ratio", "_share")) and leaf != "peak_torque_ratio":
            assert 0.0 <= v <= 1.0, (name, v)


@pytest.fixture(scope="module")
def diverged(tmp_path_factory):
    out = tmp_path_factory.mktemp("diverged") / "run"
    rc = main(DIVERGING + ["--out", str(out)])
    return rc, out


def test_a_stiff_grasp_on_the_g1s_light_wrists_diverges_and_exits_4(diverged, capfd):
    rc, out = diverged
    assert rc == EXIT_DIVERGED == 4
    m = _no_nan((out / "metrics.json").read_text())
    assert m["diverged"] is True and m["fell"] is True and m["fall_reason"] == "diverged"
    assert 0.0 < m["fall_time"] < 0.05  # the "within 0.05 s"
    assert m["sim_time"] == pytest.approx(m["fall_time"])
    assert "beyond" in m["divergence"] and not m["interrupted"]
    assert {"log.npz", "config.yaml", "metrics.json", "overview.png"} <= {p.name for p in out.iterdir()}


def test_the_log_ends_before_the_divergence_and_is_finite(diverged):
    _, out = diverged
    m = _no_nan((out / "metrics.json").read_text())
    log = Log.load(out)
    assert log.time.size >= 2 and log.time[-1] < m["fall_time"]
    assert np.isfinite(log.time).all()
    for name, values in log.channels.items():
        assert np.isfinite(values).all(), name
    # the last logged state is a humanoid's: the base near where it stood, its F/T readings below 100 x its weight
    assert np.linalg.norm(log.est.base_pose[:, :3], axis=1).max() < 2.0
    assert np.abs(log.est.foot_forces).max() < FORCE_MAX_WEIGHTS * G1_WEIGHT
    assert np.abs(log.est.hand_wrenches).max() < FORCE_MAX_WEIGHTS * G1_WEIGHT


def test_a_diverged_runs_metrics_are_null_or_physically_plausible(diverged):
    _, out = diverged
    m = _no_nan((out / "metrics.json").read_text())
    weight = Log.load(out).meta["metric_inputs"]["weight"]
    assert weight == pytest.approx(G1_WEIGHT, rel=1e-3)
    assert_plausible(m, weight, DURATION)
    assert m["max_base_tilt_deg"] is not None and m["max_base_tilt_deg"] < 5.0  # it blew up standing


def test_the_simulator_failing_amid_a_blow_up_is_a_divergence(tmp_path, monkeypatch):
    """With the state checked only once (at the first step), the same run goes on until Drake's contact solver fails
    on it (NaN): that failure, amid an implausible state, is the divergence too, not a bug."""
    monkeypatch.setattr(closed_loop, "FALL_CHECK_PERIOD", 10.0)
    out = tmp_path / "run"
    assert main(DIVERGING + ["--out", str(out), "--no-plot"]) == EXIT_DIVERGED
    m = _no_nan((out / "metrics.json").read_text())
    assert m["diverged"] and m["fall_reason"] == "diverged" and 0.0 < m["fall_time"] < 0.1
    log = Log.load(out)
    assert log.time[-1] < m["fall_time"]
    assert all(np.isfinite(v).all() for v in log.channels.values())
    assert_plausible(m, G1_WEIGHT, DURATION)


@pytest.mark.parametrize("scenario", ["step_in_place", "g1_stand"])
def test_a_normal_short_run_exits_0_and_is_not_flagged(tmp_path, scenario):
    out = tmp_path / "run"
    assert main(["run", scenario, "--duration", "0.5", "--quiet", "--no-plot", "--out", str(out)]) == 0
    m = _no_nan((out / "metrics.json").read_text())
    assert m["diverged"] is False and m["fell"] is False and m["fall_reason"] == "" and m["divergence"] == ""
    assert Log.load(out).time[-1] == pytest.approx(0.5)


class FailsAt(Block):
    """A user's block with a bug: its update raises once the simulation reaches ``at``."""

    def __init__(self, dt: float, at: float):
        super().__init__()
        self._at = at
        self.declare(state={"ticks": 1}, period=dt)

    def update(self, context, u, x, x_next):
        if context.get_time() >= self._at:
            raise RuntimeError("a bug in a user's block")
        x_next.ticks = x.ticks + 1


def test_a_failure_amid_a_sane_state_is_raised_not_called_a_divergence():
    cfg = load_resolved("stand", duration=0.2)
    loop = build_closed_loop(cfg, [BlockSpec("buggy", FailsAt(cfg.controller.period, 0.05))])
    with pytest.raises(RuntimeError, match="a bug in a user's block"):
        loop.simulate()
