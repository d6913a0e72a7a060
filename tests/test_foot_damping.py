"""FootDampingControl: signs, convergence on a compliant-sole model, saturation, swing feet untouched."""

import numpy as np
import pytest

from lomanip.config import FootDampingConfig
from lomanip.systems.block import as_block
from lomanip.systems.foot_damping import FootDampingControl

DT = 0.002
LEFT = np.array([0.0, 0.105, 0.0, 0.0, 0.0, 0.3])
RIGHT = np.array([0.0, -0.105, 0.0, 0.0, 0.0, 0.0])


def make(cfg=None, contact=(1.0, 1.0)):
    sys = as_block("damping", FootDampingControl(cfg or FootDampingConfig(wrench_filter_period=0.0, angle_leak_period=0.0), DT))
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("left_foot_pose").FixValue(ctx, LEFT)
    sys.GetInputPort("right_foot_pose").FixValue(ctx, RIGHT)
    for f in ("left", "right"):
        sys.GetInputPort(f"{f}_foot_velocity").FixValue(ctx, np.zeros(6))
    sys.GetInputPort("contact_phase").FixValue(ctx, list(contact))
    return sys, ctx


def wrench(cop_x=0.0, cop_y=0.0, fz=300.0):
    """Sole-frame wrench [tau, f] of a vertical force fz at the CoP (cop_x, cop_y)."""
    return np.array([cop_y * fz, -cop_x * fz, 0.0, 0.0, 0.0, fz])


def step(sys, ctx, desired, measured, outputs=()):
    """One tick: this tick's wrenches in, this tick's commands out (the block's outputs are its step from this
    tick's inputs: no tick of delay), then the update that keeps them. Returns the corrections (and ``outputs``)."""
    for i, f in enumerate(("left", "right")):
        sys.GetInputPort(f"{f}_foot_wrench_desired").FixValue(ctx, desired[i])
        sys.GetInputPort(f"{f}_foot_wrench_measured").FixValue(ctx, measured[i])
    corr = sys.GetOutputPort("corrections").Eval(ctx).copy()
    extra = [sys.GetOutputPort(name).Eval(ctx).copy() for name in outputs]
    ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx))
    np.testing.assert_array_equal(state(ctx), corr)  # the update keeps what the tick output
    return (corr, *extra) if outputs else corr


LAYOUT = FootDampingControl(FootDampingConfig(), DT).state_layout  # the block's state groups, by name


def state(ctx):
    """The corrections the last tick commanded (what the feet now apply): the block's state group."""
    return np.array(ctx.get_discrete_state(0).get_value()[LAYOUT["corrections"]])


def set_corrections(ctx, values):
    x = ctx.get_discrete_state(0).get_value().copy()
    x[LAYOUT["corrections"]] = values
    ctx.SetDiscreteState(0, x)


def test_cop_ahead_tilts_the_toe_up_and_left_lifts_the_left_edge():
    sys, ctx = make()
    corr = step(sys, ctx, [wrench(0.0), wrench()], [wrench(0.03), wrench()])  # measured CoP 3 cm ahead
    assert corr[1] < 0.0  # pitch about the sole y axis negative: toe up, unloads the toe
    sys, ctx = make()
    corr, pose = step(sys, ctx, [wrench(), wrench()], [wrench(0.0, 0.02), wrench()],  # CoP 2 cm to the left
                      outputs=["left_foot_pose_command"])
    assert corr[0] > 0.0  # roll about the sole x axis positive: the +y edge goes up
    # the tilt is about the sole's own axes: commanded orientation = R_ref * R(roll, pitch)
    assert pose[5] == pytest.approx(LEFT[5], abs=1e-6) and pose[3] == pytest.approx(corr[0], rel=1e-6)


def test_cop_converges_to_the_desired_one_on_a_compliant_sole():
    """Ground model: tilting the foot by theta changes the sole torque by -K theta (tau^a = tau_0 - K theta).
    The damping drives the measured CoP to the desired one."""
    sys, ctx = make()
    fz, K = 300.0, 800.0  # N, N m / rad
    desired = [wrench(0.01, -0.005, fz), wrench(0.0, 0.0, fz)]
    tau0 = wrench(0.04, 0.01, fz)[:2]  # CoP 3 cm ahead and 1.5 cm left of the desired at zero tilt
    for _ in range(3000):  # 6 s
        corr = state(ctx)  # the tilt the foot has
        tau = tau0 - K * corr[:2]
        meas = np.array([tau[0], tau[1], 0.0, 0.0, 0.0, fz])
        step(sys, ctx, desired, [meas, wrench(0.0, 0.0, fz)])
    cop = np.array([-tau[1] / fz, tau[0] / fz])
    np.testing.assert_allclose(cop, [0.01, -0.005], atol=1e-4)


def test_corrections_stay_bounded_under_a_persistent_error():
    """A persistent 5 cm CoP error the feet never reduce: the tilt moves at exactly max_angular_velocity until it
    reaches max_angle, then holds there, and the velocity command (the pose command's derivative) drops to zero."""
    cfg = FootDampingConfig(wrench_filter_period=0.0, max_angle=0.1, max_angular_velocity=0.05, angle_leak_period=0.0,
                            cop_admittance=0.005)
    sys, ctx = make(cfg)
    prev = np.zeros(6)
    for k in range(1500):  # 3 s; A e = 0.005 * 15 N m = 0.075 rad/s > 0.05: rate saturated, 0.1 rad reached at 2 s
        corr = step(sys, ctx, [wrench(), wrench()], [wrench(0.05, 0.05), wrench(-0.05)])
        moved = np.abs(corr[[0, 1, 3]] - prev[[0, 1, 3]])
        if k < 999:
            np.testing.assert_allclose(moved, 0.05 * DT, rtol=1e-9)
        elif k > 1000:
            np.testing.assert_array_equal(moved, 0.0)
        prev = corr
    np.testing.assert_allclose(np.abs(corr[[0, 1, 3]]), [0.1, 0.1, 0.1])  # angle saturated (right: pitch only)
    assert corr[2] == 0.0  # no roll error on the right foot
    for f in ("left", "right"):
        np.testing.assert_array_equal(sys.GetOutputPort(f"{f}_foot_velocity_command").Eval(ctx)[3:], 0.0)


def test_velocity_command_is_the_pose_commands_derivative():
    """Through the rate-saturated ramp and into the angle bound, the commanded angular velocity is the finite
    difference of the commanded orientation (the IK tracks both; a velocity pushing against a held pose would fight
    the position task)."""
    cfg = FootDampingConfig(wrench_filter_period=0.0, max_angle=0.02, max_angular_velocity=0.05, angle_leak_period=0.0)
    sys, ctx = make(cfg)
    pose_prev = LEFT.copy()  # no correction yet
    for k in range(400):  # the bound is reached after 200 ticks
        _, pose, vel = step(sys, ctx, [wrench(), wrench()], [wrench(0.05, 0.0), wrench()],
                            outputs=["left_foot_pose_command", "left_foot_velocity_command"])
        omega = vel[3:]
        # the step from the previous pose command is the rate this tick commands
        from lomanip.spatial import orientation_error, rotation_rpy

        step_w = orientation_error(pose[3:], rotation_rpy(pose_prev[3:])) / DT
        np.testing.assert_allclose(omega, step_w, atol=1e-9)
        pose_prev = pose
    np.testing.assert_array_equal(omega, 0.0)


def test_force_difference_control_lowers_the_under_loaded_foot_and_converges():
    sys, ctx = make()
    Kz = 2e5  # N/m vertical sole stiffness
    desired = [wrench(fz=350.0), wrench(fz=262.0)]
    f0 = np.array([300.0, 312.0])  # left under-loaded
    corr = step(sys, ctx, desired, [wrench(fz=f0[0]), wrench(fz=f0[1])])
    assert corr[4] < 0.0 < corr[5]  # left foot down, right foot up
    for _ in range(5000):  # 10 s
        corr = state(ctx)  # the offsets the feet have
        f = f0 - Kz * corr[4:] + Kz * corr[4:].mean()  # lowering a foot loads it; the total stays m g
        step(sys, ctx, desired, [wrench(fz=f[0]), wrench(fz=f[1])])
    assert (f[0] - f[1]) == pytest.approx(350.0 - 262.0, abs=1.0)
    assert abs(corr[4] + corr[5]) < 1e-4  # vertical drift compensation keeps the mean offset at zero


def test_swing_foot_follows_its_reference_untouched():
    sys, ctx = make(contact=(1.0, 0.0))
    swing_ref = np.array([0.1, -0.105, 0.05, 0.0, 0.0, 0.1])
    sys.GetInputPort("right_foot_pose").FixValue(ctx, swing_ref)
    sys.GetInputPort("right_foot_velocity").FixValue(ctx, [0.3, 0, 0.1, 0, 0, 0.2])
    for _ in range(50):
        step(sys, ctx, [wrench(fz=600), np.zeros(6)], [wrench(0.03, 0.01, 600), wrench(0.05, 0.05, 50)])
    np.testing.assert_array_equal(sys.GetOutputPort("right_foot_pose_command").Eval(ctx), swing_ref)
    np.testing.assert_array_equal(sys.GetOutputPort("right_foot_velocity_command").Eval(ctx), [0.3, 0, 0.1, 0, 0, 0.2])
    corr = sys.GetOutputPort("corrections").Eval(ctx)
    assert corr[2] == corr[3] == corr[5] == 0.0
    assert corr[1] < 0.0  # the support foot is still damped


def test_leaky_corrections_settle_at_admittance_times_leak_times_error():
    """With the leak T, a persistent torque error e gives the steady correction A T e (a first-order lag)."""
    cfg = FootDampingConfig(wrench_filter_period=0.0, cop_admittance=0.005, angle_leak_period=0.3)
    sys, ctx = make(cfg)
    meas = wrench(0.02, 0.0, 300.0)  # 2 cm ahead: tau_y error = -6 N m
    for _ in range(1500):  # 3 s = 10 leak periods
        corr = step(sys, ctx, [wrench(fz=300.0), wrench(fz=300.0)], [meas, wrench(fz=300.0)])
    assert corr[1] == pytest.approx(0.005 * 0.3 * (-6.0), rel=1e-3)


def test_vertical_drift_compensation_returns_the_mean_height_offset_to_zero():
    """Equal measured and desired forces (no difference error), both feet raised 1 cm: the mean offset decays as
    (1 - vdc_frequency dt)^k."""
    cfg = FootDampingConfig(wrench_filter_period=0.0, angle_leak_period=0.0)
    sys, ctx = make(cfg)
    set_corrections(ctx, [0.0, 0.0, 0.0, 0.0, 0.01, 0.01])
    for _ in range(1000):  # 2 s
        corr = step(sys, ctx, [wrench(fz=300.0), wrench(fz=300.0)], [wrench(fz=300.0), wrench(fz=300.0)])
    expected = 0.01 * (1.0 - cfg.vdc_frequency * DT) ** 1000
    np.testing.assert_allclose(corr[4:], [expected, expected], rtol=1e-9)
    assert expected < 0.01 * 0.2  # it did decay (vdc_frequency 1/s)


def test_a_lifted_foot_releases_its_corrections_over_the_release_period():
    cfg = FootDampingConfig(wrench_filter_period=0.0, angle_leak_period=0.0)
    sys, ctx = make(cfg)
    start = np.array([0.01, -0.02, 0.015, -0.01, 0.002, -0.002])
    set_corrections(ctx, start)
    sys.GetInputPort("contact_phase").FixValue(ctx, [1.0, 0.0])  # the right foot lifts off
    for _ in range(25):
        corr = step(sys, ctx, [wrench(fz=600.0), np.zeros(6)], [wrench(fz=600.0), np.zeros(6)])
    decay = np.exp(-25 * DT / cfg.release_period)  # exactly discretised: e^(-t / T)
    np.testing.assert_allclose(corr[[2, 3, 5]], start[[2, 3, 5]] * decay, rtol=1e-9)
    np.testing.assert_allclose(corr[[0, 1]], start[[0, 1]], atol=1e-12)  # no CoP error on the stance foot
