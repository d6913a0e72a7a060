"""PAL Talos (from example-robot-data) in the closed loop: tests/robot_acceptance.py, and test cases 1-3 at the
paper's magnitudes (Talos weighs about what the paper's HRP-5P does)."""

import pytest

from robot_acceptance import *  # noqa: F401,F403  (the acceptance tests, run for this robot)
from robot_acceptance import skip_unless_installed

pytestmark = [pytest.mark.slow, skip_unless_installed("talos")]


@pytest.fixture(scope="module")
def robot():
    return "talos"


def test_test_case_1_at_the_papers_50N(scenario_run):
    log, m = scenario_run("talos_test_case_1")
    assert not m["fell"]
    assert abs(log["ref.left_hand_wrench"][-1, 3]) == pytest.approx(50.0, rel=1e-3)


def test_test_case_3_at_the_papers_magnitudes_does_not_fall(scenario_run):
    log, m = scenario_run("talos_test_case_3")
    assert not m["fell"]
    assert log.time[-1] >= 34.0 - 1e-9


def test_test_case_2_at_the_papers_200N_sways_with_kappa(scenario_run):
    """200 N per hand up, then down, 0.25 m ahead of the feet: it stands, and the lateral sway scales with kappa
    (eq. 3d) within 15 %, as the paper's Fig. 9."""
    _, m = scenario_run("talos_test_case_2")
    assert not m["fell"]
    up, down = m["force_phases"]["up"], m["force_phases"]["down"]
    assert up["kappa_ref"] < 0.6 and down["kappa_ref"] > 1.4
    ratio = down["com_sway_y_amp"] / up["com_sway_y_amp"]
    assert ratio == pytest.approx(down["kappa_ref"] / up["kappa_ref"], rel=0.15)


def test_test_case_2_with_the_hands_at_the_nominal_reach_falls_on_the_torso_and_hip_limits(scenario_run):
    """At the nominal posture's reach (0.43 m ahead) the 400 N push-down's moment needs more than the URDF gives the
    torso pitch (200 N m) and the hip pitch (160 N m): the robot falls once they saturate, a limit of the robot."""
    from lomanip.metrics import torque_peaks

    nominal = [f"plan.{h}_hand.position=null" for h in ("left", "right")]
    log, m = scenario_run("talos_test_case_2", *nominal)
    assert m["fell"] and m["fall_time"] > 9.0  # in the push-down ramp (8 to 9.6 s)
    peak = {j: p / lim for j, (p, lim) in torque_peaks(log, m["fall_time"] - 0.5, m["fall_time"]).items()}
    assert peak["torso_2_joint"] >= 0.99
    assert max(peak["leg_left_3_joint"], peak["leg_right_3_joint"]) >= 0.99
