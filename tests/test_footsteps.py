"""Footstep timeline, ZMP waypoints and swing trajectories against hand-computed values; invalid plans raise."""

import math

import numpy as np
import pytest

from lomanip.footsteps import (
    Footstep,
    FootstepPlan,
    FootstepPlanError,
    StepLimits,
    relative_pose,
    step_in_place,
    walk,
)

L0 = np.array([0.0, 0.105, 0.0])
R0 = np.array([0.0, -0.105, 0.0])


def three_step_plan(**shape):
    # T = 0.8 s, r = 0.25: double support 0.1 s at each end of a step, swing 0.6 s
    return FootstepPlan(
        L0,
        R0,
        [
            Footstep("left", 0.10, 0.105, 0.0, start=1.0, duration=0.8, double_support_ratio=0.25),
            Footstep("right", 0.20, -0.105, 0.0, start=1.8, duration=0.8, double_support_ratio=0.25),
            Footstep("left", 0.20, 0.105, 0.0, start=2.6, duration=0.8, double_support_ratio=0.25),
        ],
        **shape,
    )


def test_phase_timeline_of_three_steps():
    phases = three_step_plan().phases()
    expect = [
        ("double", 0.0, 1.1, None),
        ("single", 1.1, 1.7, "left"),
        ("double", 1.7, 1.9, None),
        ("single", 1.9, 2.5, "right"),
        ("double", 2.5, 2.7, None),
        ("single", 2.7, 3.3, "left"),
        ("double", 3.3, 3.4, None),
    ]
    assert len(phases) == len(expect)
    for ph, (kind, t0, t1, swing) in zip(phases, expect):
        assert ph.kind == kind and ph.swing == swing
        assert ph.start == pytest.approx(t0) and ph.end == pytest.approx(t1)
    assert phases[1].support == ("right",)


def test_zmp_waypoints_of_three_steps():
    wps = three_step_plan().zmp_waypoints()
    expect = [
        (0.0, (0.0, 0.0)),
        (1.0, (0.0, 0.0)), (1.1, (0.0, -0.085)), (1.7, (0.0, -0.085)), (1.8, (0.05, 0.0)),
        (1.8, (0.05, 0.0)), (1.9, (0.10, 0.085)), (2.5, (0.10, 0.085)), (2.6, (0.15, 0.0)),
        (2.6, (0.15, 0.0)), (2.7, (0.20, -0.085)), (3.3, (0.20, -0.085)), (3.4, (0.20, 0.0)),
    ]  # support-foot ZMP 2 cm inwards of the sole centre
    assert len(wps) == len(expect)
    for (t, z), (te, ze) in zip(wps, expect):
        assert t == pytest.approx(te)
        np.testing.assert_allclose(z, ze, atol=1e-12)


def test_reference_zmp_is_cubic_between_waypoints():
    plan = three_step_plan()
    t = np.array([0.5, 1.05, 1.4, 1.75, 5.0])
    z = plan.sample_zmp(t)
    np.testing.assert_allclose(z[0], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(z[1], [0.0, -0.0425], atol=1e-12)  # half-way through the cubic: half-way in space
    np.testing.assert_allclose(z[2], [0.0, -0.085], atol=1e-12)  # held on the support foot during the swing
    np.testing.assert_allclose(z[3], [0.025, -0.0425], atol=1e-12)
    np.testing.assert_allclose(z[4], [0.20, 0.0], atol=1e-12)  # after the plan: midpoint of the final feet
    # zero-velocity joins: the ZMP rate vanishes at a waypoint
    dz = (plan.sample_zmp([1.1 + 1e-6]) - plan.sample_zmp([1.1 - 1e-6])) / 2e-6
    assert np.abs(dz).max() < 1e-4


def test_swing_trajectory_shape_and_velocity():
    plan = three_step_plan(swing_window=(0.25, 0.75))  # BWC's shape
    t = np.array([1.05, 1.22, 1.4, 1.6, 1.75])  # left swing is [1.1, 1.7)
    left = plan.sample_feet(t)["left"]
    assert list(left["contact"]) == [True, False, False, False, True]
    # 20 % into the swing: lifted, horizontally still at the start (held for 25 %)
    assert left["pose"][1, 0] == pytest.approx(0.0, abs=1e-12) and left["pose"][1, 2] > 0.0
    # half-way: apex height, half-way horizontally
    assert left["pose"][2, 2] == pytest.approx(0.05)
    assert left["pose"][2, 0] == pytest.approx(0.05)
    # 83 % into the swing: already at the target horizontally (held for the last 25 %), still above ground
    assert left["pose"][3, 0] == pytest.approx(0.10) and left["pose"][3, 2] > 0.0
    assert left["pose"][4, 0] == pytest.approx(0.10) and left["pose"][4, 2] == 0.0
    # velocities are the time derivatives of the poses
    ts = np.linspace(1.1005, 1.6995, 200)
    h = 1e-6
    p1, p0 = plan.sample_feet(ts + h)["left"]["pose"], plan.sample_feet(ts - h)["left"]["pose"]
    v = plan.sample_feet(ts)["left"]["velocity"]
    np.testing.assert_allclose(v[:, :3], (p1[:, :3] - p0[:, :3]) / (2 * h), atol=1e-4)
    # the support foot does not move
    right = plan.sample_feet(t)["right"]
    np.testing.assert_allclose(right["pose"][:, :2], np.tile(R0[:2], (5, 1)))
    assert right["contact"].all()


def test_default_swing_moves_over_the_whole_swing_and_quintic_starts_without_acceleration():
    t = np.array([1.1, 1.16, 1.4, 1.64, 1.7 - 1e-9])  # left swing [1.1, 1.7): 0, 10, 50, 90, 100 %
    left = three_step_plan().sample_feet(t)["left"]
    s = np.array([0.0, 0.1, 0.5, 0.9, 1.0])
    np.testing.assert_allclose(left["pose"][:, 0], 0.10 * s * s * (3 - 2 * s), atol=1e-7)  # cubic over the whole swing
    np.testing.assert_allclose(left["velocity"][[0, 4], 0], 0.0, atol=1e-6)  # starts and lands at rest
    assert left["velocity"][2, 0] == pytest.approx(1.5 * 0.10 / 0.6)  # peak speed 1.5 d / T at mid-swing
    quintic = three_step_plan(swing_profile="quintic").sample_feet(t)["left"]
    np.testing.assert_allclose(quintic["pose"][:, 0], 0.10 * s**3 * (10 - 15 * s + 6 * s * s), atol=1e-7)
    # zero acceleration at lift-off: the speed grows as s^2 (cubic: as s)
    v = three_step_plan(swing_profile="quintic").sample_feet(np.array([1.1006, 1.1012]))["left"]["velocity"][:, 0]
    assert v[1] / v[0] == pytest.approx(4.0, rel=0.01)
    with pytest.raises(FootstepPlanError, match="swing_window"):
        three_step_plan(swing_window=(0.6, 0.4))
    with pytest.raises(FootstepPlanError, match="swing_profile"):
        three_step_plan(swing_profile="linear")


def test_invalid_plans_raise_naming_the_step():
    with pytest.raises(FootstepPlanError, match=r"footstep 1 \(left.*cross"):
        FootstepPlan(L0, R0, [Footstep("right", 0, -0.105, 0, 1.0), Footstep("left", 0.0, -0.15, 0, 1.8)])
    with pytest.raises(FootstepPlanError, match=r"footstep 0 .*forward step 0\.200 m exceeds"):
        FootstepPlan(L0, R0, [Footstep("left", 0.2, 0.105, 0, 1.0)])
    with pytest.raises(FootstepPlanError, match=r"footstep 0 .*lateral step"):
        FootstepPlan(L0, R0, [Footstep("left", 0.0, 0.25, 0, 1.0)])
    with pytest.raises(FootstepPlanError, match=r"footstep 0 .*yaw step 20\.00 deg"):
        FootstepPlan(L0, R0, [Footstep("left", 0.0, 0.105, math.radians(20), 1.0)])
    with pytest.raises(FootstepPlanError, match=r"footstep 1 .*starts before the previous step ends"):
        FootstepPlan(L0, R0, [Footstep("left", 0.0, 0.105, 0, 1.0), Footstep("right", 0.0, -0.105, 0, 1.5)])
    with pytest.raises(FootstepPlanError, match=r"footstep 0 .*double_support_ratio"):
        FootstepPlan(L0, R0, [Footstep("left", 0.0, 0.105, 0, 1.0, double_support_ratio=1.0)])
    with pytest.raises(FootstepPlanError, match="initial feet"):
        FootstepPlan(R0, L0, [])


def test_step_in_place_alternates_on_the_spot():
    plan = step_in_place(np.zeros(3), num_steps=4, start=1.0, duration=0.8, first_foot="right")
    assert [s.foot for s in plan.steps] == ["right", "left", "right", "left"]
    assert [s.start for s in plan.steps] == pytest.approx([1.0, 1.8, 2.6, 3.4])
    assert plan.end_time == pytest.approx(4.2)
    for s in plan.steps:
        assert abs(s.y) == pytest.approx(0.105) and s.x == 0.0


def test_walk_forward_then_turn_respects_limits_and_reaches_goal():
    lim = StepLimits()
    plan = walk(np.zeros(3), [(2.0, 0.0, 0.0), (0.0, 0.0, math.radians(90.0))], start=1.0, limits=lim)
    # 2 m / 0.15 m -> 14 steps + a closing step; 90 deg / 12.5 deg -> 8 steps + a closing step
    assert len(plan.steps) == 15 + 9
    feet = plan.feet_before_step()[-1]
    mid = 0.5 * (feet["left"] + feet["right"])
    np.testing.assert_allclose(mid, [2.0, 0.0, math.radians(90.0)], atol=1e-9)
    assert relative_pose(feet["right"], feet["left"])[1] == pytest.approx(lim.nominal_width)
    # the turn is led by the left foot
    assert plan.steps[15].foot == "left"
