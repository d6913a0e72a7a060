"""Closed loop on the simulated JVRC-1: stand, push, step in place, walk."""

import numpy as np
import pytest

from lomanip.metrics import tilt_deg
from robot_acceptance import check_stand, check_step_in_place, check_walk

pytestmark = pytest.mark.slow


def test_stand_10s(scenario_run):
    log, m = scenario_run("stand")
    check_stand(log, m)


def test_push_100N_for_0p1s_while_standing(scenario_run):
    push = lambda t, f: f"{{time: {t}, ramp: 0.0, force: {f}}}"  # noqa: E731
    log, m = scenario_run("stand", data=f"""
duration: 6.0
plan: {{footsteps: {{kind: none}}}}
sim:
  loads:
    - body: PELVIS_S
      profile:
        levels: [{push(1.0, [100, 0, 0])}, {push(1.1, [0, 0, 0])}, {push(2.5, [0, 100, 0])}, {push(2.6, [0, 0, 0])},
                 {push(4.0, [-100, 0, 0])}, {push(4.1, [0, 0, 0])}]
""")
    assert not m["fell"]
    assert m["max_base_tilt_deg"] <= 5.0
    # each push was felt, in its direction: the 10 N s impulse moves the DCM by at most what it would with the ZMP
    # held, J / (m omega) (e^{omega tau} - 1) / (omega tau) = 5.5 cm, and the ST's ZMP reaction takes part of that;
    # and recovered from
    from lomanip.dynamics import omega

    w = omega(0.825)
    open_loop = 10.0 / (62.4 * w) * np.expm1(0.1 * w) / (0.1 * w)
    t, e = log.time, log["st.dcm_error"]
    for t0, axis, sign in ((1.0, 0, 1.0), (2.5, 1, 1.0), (4.0, 0, -1.0)):
        window = (t >= t0) & (t < t0 + 1.0)
        peak = e[window, axis][np.argmax(np.abs(e[window, axis]))]
        assert 0.25 * open_loop < sign * peak < open_loop, (t0, peak, open_loop)
    assert np.abs(log["st.dcm_error"][-1]).max() < 0.005


def test_step_in_place_20s(scenario_run):
    check_step_in_place(*scenario_run("step_in_place"))


def test_walk_2m_then_turn_90deg(scenario_run):
    log, m = scenario_run("walk")
    check_walk(log, m)
    assert tilt_deg(log["est.base_pose"][:, 3:]).max() <= 5.0
