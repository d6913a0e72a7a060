"""Cart pushing across a sticky region (friction 0.60 where the controller expects 0.10): the force-error
compensation is what keeps the robot up; without it the robot falls there."""

import numpy as np
import pytest


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(scenario_run):
    return {
        "full": scenario_run("cart_pushing_sticky_region"),
        "no_compensation": scenario_run("cart_pushing_sticky_region", "st.force_error_compensation=false"),
    }


def _push(log) -> np.ndarray:
    """Pushing force on the cart along x, both hands, from the wrist sensors [N]."""
    return -log["est.hand_wrenches"].reshape(-1, 2, 9)[:, :, 6].sum(axis=1)


def _planned_push(log) -> float:
    """The largest pushing force the reference generator planned (both hands, from the expected friction) [N]."""
    return float((-(log["ref.left_hand_wrench"][:, 3] + log["ref.right_hand_wrench"][:, 3])).max())


def test_the_full_method_pushes_the_cart_through_the_sticky_region(runs):
    log, m = runs["full"]
    assert not m["fell"], m["fall_reason"]
    assert m["max_base_tilt_deg"] <= 5.0
    assert m["object_max_tilt_deg"] <= 5.0
    assert m["object_final_error_m"] <= 0.05
    # the hands really pushed several times the planned force there, and the sensor chain measured the cart's dynamics
    b = m["regions"]["b"]
    assert b["duration"] >= 0.5
    assert abs(b["push_rel_error"]) <= 0.15
    assert b["push_mean"] >= 5.0 * _planned_push(log)


def test_without_compensation_the_robot_falls_in_the_sticky_region(runs):
    """Same plan, same floor: the uncompensated robot falls while its hands meet the sticky region's resistance
    (the stretch where the full method's hands push more than 3x the plan), not before."""
    log_full, _ = runs["full"]
    _, off = runs["no_compensation"]
    assert off["fell"]
    sticky = log_full.time[_push(log_full) > 3.0 * _planned_push(log_full)]
    assert sticky.size and sticky[0] < off["fall_time"] < sticky[-1]
