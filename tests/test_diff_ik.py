"""DifferentialIK on the control robot alone: targets reached, joint limits respected, graceful when out of reach."""

import math

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from lomanip.config import IkConfig
from lomanip.ik import IkTargets, WholeBodyIK, integrate_configuration
from lomanip.ik.tasks import BaseOrientationTask
from lomanip.layouts import FEET, HANDS
from lomanip.posture import control_robot
from lomanip.spatial import rotation_log, rotation_rpy, rpy_from_rotation
from lomanip.systems.block import as_block
from lomanip.systems.diff_ik import DifferentialIK

DT = 0.002


@pytest.fixture(scope="module")
def robot():
    return control_robot()


def nominal_targets(ik, robot):
    ik.set_q(robot.q_nominal)
    feet = np.zeros((2, 6))
    hands = np.zeros((2, 6))
    for i, s in enumerate(FEET):
        p, R = ik.frame_pose(f"{s}_sole")
        feet[i, :3] = p
    for i, s in enumerate(HANDS):
        p, R = ik.frame_pose(f"{s}_gripper")
        hands[i, :3], hands[i, 3:] = p, rpy_from_rotation(R)
    return IkTargets(ik.com(), np.zeros(3), feet, np.zeros((2, 6)), hands, np.array([True, True]), 0.0)


def errors(ik, q, t):
    ik.set_q(q)
    out = {"com": np.linalg.norm(ik.com() - t.com)}
    for i, s in enumerate(FEET):
        p, R = ik.frame_pose(f"{s}_sole")
        out[f"{s}_sole"] = (np.linalg.norm(p - t.foot_pose[i, :3]),
                            math.degrees(np.linalg.norm(rotation_log(rotation_rpy(t.foot_pose[i, 3:]) @ R.T))))
    for i, s in enumerate(HANDS):
        p, R = ik.frame_pose(f"{s}_gripper")
        out[f"{s}_gripper"] = (np.linalg.norm(p - t.hand_pose[i, :3]),
                               math.degrees(np.linalg.norm(rotation_log(rotation_rpy(t.hand_pose[i, 3:]) @ R.T))))
    return out


def within_limits(robot, q):
    lo, hi = robot.plant.GetPositionLowerLimits(), robot.plant.GetPositionUpperLimits()
    return bool(np.all(q[7:] >= lo[7:] - 1e-9) and np.all(q[7:] <= hi[7:] + 1e-9))


def test_targets_2cm_5deg_away_are_reached_within_50_ticks(robot):
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    t = nominal_targets(ik, robot)
    t.com = t.com + [0.02, -0.01, -0.01]
    t.foot_pose[0] += [0.02, 0.0, 0.01, 0.0, math.radians(5), 0.0]  # left sole 2.2 cm, 5 deg pitch
    t.foot_pose[1] += [-0.01, -0.01, 0.0, 0.0, 0.0, math.radians(-5)]  # right sole 1.4 cm, 5 deg yaw
    t.base_yaw = math.radians(-2.5)
    t.hand_pose[0] += [0.02, 0.0, 0.0, math.radians(5), 0.0, 0.0]
    t.hand_pose[1] += [0.0, 0.0, 0.02, 0.0, math.radians(5), 0.0]
    q = robot.q_nominal.copy()
    for _ in range(50):
        q, v = ik.step(q, t)
        assert within_limits(robot, q)
        assert np.all(np.abs(v[6:]) <= robot.plant.GetVelocityUpperLimits()[6:] + 1e-9)
    e = errors(ik, q, t)
    assert e["com"] < 1e-3
    for name in ("left_sole", "right_sole", "left_gripper", "right_gripper"):
        assert e[name][0] < 1e-3 and e[name][1] < 0.5, (name, e[name])


@pytest.mark.parametrize("offset,limited", [([0.8, 0.3, 0.6], False), ([-0.6, 0.0, 0.0], True)])
def test_joint_limits_hold_and_out_of_reach_degrades_gracefully(robot, offset, limited):
    """A hand target far in front (the arm stretches) or behind the back (the shoulder runs into its limits)."""
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    t = nominal_targets(ik, robot)
    start = t.hand_pose[0, :3].copy()
    t.hand_pose[0, :3] += offset
    q = robot.q_nominal.copy()
    lo, hi = robot.plant.GetPositionLowerLimits()[7:], robot.plant.GetPositionUpperLimits()[7:]
    margin = math.radians(IkConfig().joint_limit_margin_deg)

    def run(q, ticks):
        for _ in range(ticks):
            q, v = ik.step(q, t)
            assert np.all(np.isfinite(q))
            assert np.min(np.minimum(q[7:] - lo, hi - q[7:])) >= margin - 1e-9  # the IK keeps its own margin
        ik.set_q(q)
        return q, np.linalg.norm(ik.frame_pose("left_gripper")[0] - t.hand_pose[0, :3])

    q, d1 = run(q, 1600)  # 3.2 s: the hand moves at most max_feedback_speed
    d0 = np.linalg.norm(start - t.hand_pose[0, :3])
    assert d1 < d0 - 0.05  # it moved the hand towards the target ...
    q, d2 = run(q, 400)
    assert d1 - d2 < 1e-3  # ... and had settled: as close as it can get
    e = errors(ik, q, t)  # the feet did not let go to chase the hand
    assert e["left_sole"][0] < 1e-3 and e["right_sole"][0] < 1e-3
    if limited:
        assert ik.osqp_calls > 0  # the limits became active and the bounded QP handled them
        assert np.min(np.minimum(q[7:] - lo, hi - q[7:])) == pytest.approx(margin, abs=1e-6)  # at the margin


def test_com_jacobian_from_the_mass_matrix_is_drakes(robot):
    """The IK's CoM Jacobian (mass-matrix rows of the base translation / M) equals Drake's CoM Jacobian, and
    predicts the CoM displacement of a small step in every generalized velocity direction."""
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    rng = np.random.default_rng(3)
    W = robot.plant.world_frame()
    for _ in range(5):
        q = robot.q_nominal.copy()
        q[4:7] += rng.normal(0.0, 0.3, 3)
        q[7:] += rng.normal(0.0, 0.2, q.size - 7)
        quat = rng.normal(size=4)
        q[:4] = quat / np.linalg.norm(quat)
        ik.set_q(q)
        J = ik.com_jacobian()
        J_drake = robot.plant.CalcJacobianCenterOfMassTranslationalVelocity(ik.ctx, JacobianWrtVariable.kV, W, W)
        np.testing.assert_allclose(J, J_drake, atol=1e-12)
        c0, v, h = ik.com(), rng.normal(size=q.size - 1), 1e-6
        ik.set_q(integrate_configuration(q, v, h))
        np.testing.assert_allclose((ik.com() - c0) / h, J @ v, atol=1e-5)


def test_configuration_integration_is_exact_for_the_base_rotation():
    q = np.zeros(39)
    q[0] = 1.0
    v = np.zeros(38)
    v[2] = 1.0  # 1 rad/s yaw
    for _ in range(500):
        q = integrate_configuration(q, v, DT)
    assert np.linalg.norm(q[:4]) == pytest.approx(1.0, abs=1e-12)
    assert 2 * math.atan2(q[3], q[0]) == pytest.approx(1.0, abs=1e-9)  # 1 rad after 1 s


def test_leaf_system_outputs_the_control_robot_joints_in_actuator_order(robot):
    """The desired state follows the plant's own actuator order (what its desired-state port expects), checked
    against distinct joint values so that no two joints can be swapped unseen."""
    q0 = robot.q_nominal.copy()
    q0[7:] += 1e-3 * np.arange(1, q0.size - 6)
    sys = as_block("ik", DifferentialIK(robot, IkConfig(), DT, q0, robot.q_nominal, np.array([0, 0, 0.825])))
    ctx = sys.CreateDefaultContext()
    x = sys.GetOutputPort("desired_state").Eval(ctx)
    plant = robot.plant
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    assert len(actuators) == x.size // 2
    for k, actuator in enumerate(actuators):
        assert x[k] == q0[actuator.joint().position_start()], actuator.name()
    assert np.all(x[len(actuators):] == 0.0)


def test_static_torques_are_drakes_inverse_dynamics_at_rest(robot):
    """static_torques = -(tau_g + sum J^T W) at the solve's configuration: Drake's inverse dynamics with zero velocity
    and acceleration, gravity and the wrenches applied at the sole and gripper frame origins."""
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    targets = nominal_targets(ik, robot)
    rng = np.random.default_rng(7)
    q = robot.q_nominal.copy()
    q[7:] += rng.normal(0.0, 0.2, q.size - 7)
    q[4:7] += [1.0, -0.5, 0.1]
    quat = rng.normal(size=4)
    q[:4] = quat / np.linalg.norm(quat)  # a rotated base: world and body axes differ
    targets.hand_active = np.array([True, False])  # the right gripper's rows are zero: its wrench must not count
    ik.solve(q, targets)
    feet, hands = rng.normal(0.0, 50.0, (2, 6)), rng.normal(0.0, 20.0, (2, 6))
    tau = ik.static_torques(feet, hands)
    plant, ctx, W = robot.plant, ik.ctx, robot.plant.world_frame()
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)  # gravity (the only force element; v = 0)
    frames = [robot.sole_frames[s] for s in FEET] + [robot.gripper_frames[s] for s in HANDS]
    for frame, w in zip(frames[:3], [*feet, hands[0]]):
        p_BF_W = frame.body().EvalPoseInWorld(ctx).rotation() @ frame.GetFixedPoseInBodyFrame().translation()
        frame.body().AddInForce(ctx, p_BF_W, SpatialForce(w[:3], w[3:]), W, forces)
    expected = plant.CalcInverseDynamics(ctx, np.zeros(plant.num_velocities()), forces)
    np.testing.assert_allclose(tau, expected, atol=1e-9 * np.abs(expected).max())


@pytest.mark.parametrize("enabled", [True, False])
def test_leaf_system_feeds_forward_the_static_torques_in_actuator_order(robot, enabled):
    """After one tick the ``feedforward_torque`` output is the static torques of the solve's configuration under the QP's
    foot wrenches (feet in contact) and the hand wrenches, in actuator order; zero when ``torque_feedforward`` is off."""
    cfg = IkConfig(torque_feedforward=enabled)
    sys = as_block("ik", DifferentialIK(robot, cfg, DT, robot.q_nominal, robot.q_nominal, np.array([0, 0, 0.825])))
    ctx = sys.CreateDefaultContext()
    ik = WholeBodyIK(robot, cfg, DT, robot.q_nominal)
    t = nominal_targets(ik, robot)
    sys.GetInputPort("com_target").FixValue(ctx, t.com)
    for name in ("com_vel_target", "com_acc_command"):
        sys.GetInputPort(name).FixValue(ctx, np.zeros(3))
    sys.GetInputPort("hands_active").FixValue(ctx, np.ones(2))
    sys.GetInputPort("contact_phase").FixValue(ctx, np.array([1.0, 0.0]))  # the right foot swings
    feet = np.array([[1.0, -2.0, 0.5, 3.0, -1.0, 600.0], [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]])
    hands = np.zeros((2, 9))
    hands[:, 3:] = [[0.0, 1.0, 0.0, -30.0, 0.0, 0.0], [0.0, -1.0, 0.0, -30.0, 0.0, 0.0]]
    for i, s in enumerate(FEET):
        sys.GetInputPort(f"{s}_foot_pose").FixValue(ctx, t.foot_pose[i])
        sys.GetInputPort(f"{s}_foot_velocity").FixValue(ctx, np.zeros(6))
        sys.GetInputPort(f"{s}_sole_measured").FixValue(ctx, t.foot_pose[i])
        sys.GetInputPort(f"{s}_foot_wrench").FixValue(ctx, feet[i])
    for i, s in enumerate(HANDS):
        sys.GetInputPort(f"{s}_hand_pose").FixValue(ctx, t.hand_pose[i])
    sys.GetInputPort("hand_wrenches").FixValue(ctx, hands.ravel())
    from pydrake.systems.analysis import Simulator

    sim = Simulator(sys, ctx)
    sim.AdvanceTo(0.5 * DT)  # the tick at t = 0
    out = sys.GetOutputPort("feedforward_torque").Eval(ctx)
    if not enabled:
        assert np.all(out == 0.0)
        return
    ik.solve(robot.q_nominal, t)
    tau = ik.static_torques(np.array([feet[0], np.zeros(6)]), hands[:, 3:])
    for k, name in enumerate(robot.joint_names):
        assert out[k] == pytest.approx(tau[robot.plant.GetJointByName(name).velocity_start()], abs=1e-9)


def _ik_block(robot, contact=(1.0, 1.0), sole_shift=(0.0, 0.0), cfg=None):
    """DifferentialIK with every input fixed at the nominal posture's targets; the measured soles shifted by
    ``sole_shift`` (xy) from the control robot's."""
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    t = nominal_targets(ik, robot)
    sys = as_block("ik", DifferentialIK(robot, cfg or IkConfig(), DT, robot.q_nominal, robot.q_nominal, t.com))
    ctx = sys.CreateDefaultContext()
    sys.GetInputPort("com_target").FixValue(ctx, t.com)
    sys.GetInputPort("com_vel_target").FixValue(ctx, np.zeros(3))
    sys.GetInputPort("com_acc_command").FixValue(ctx, np.zeros(3))
    sys.GetInputPort("hands_active").FixValue(ctx, [1.0, 1.0])
    sys.GetInputPort("contact_phase").FixValue(ctx, list(contact))
    for i, s in enumerate(FEET):
        sys.GetInputPort(f"{s}_foot_pose").FixValue(ctx, t.foot_pose[i])
        sys.GetInputPort(f"{s}_foot_velocity").FixValue(ctx, np.zeros(6))
        measured = t.foot_pose[i].copy()
        measured[:2] += sole_shift
        sys.GetInputPort(f"{s}_sole_measured").FixValue(ctx, measured)
        sys.GetInputPort(f"{s}_foot_wrench").FixValue(ctx, np.zeros(6))
    for i, s in enumerate(HANDS):
        sys.GetInputPort(f"{s}_hand_pose").FixValue(ctx, t.hand_pose[i])
    sys.GetInputPort("hand_wrenches").FixValue(ctx, np.zeros(18))
    return sys, ctx, t


def test_the_control_robot_is_re_anchored_to_the_measured_stance_soles(robot):
    """The real robot stands 1 cm / 2 cm off the control robot: the anchor offset follows that shift as a first-order
    lag (anchor_period), and the control robot's CoM moves by -offset (world targets shifted into its frame) while
    its stance soles stay put (their shift is the one they had at touchdown)."""
    shift = np.array([0.01, 0.02])
    sys, ctx, t = _ik_block(robot, sole_shift=shift)
    T = IkConfig().anchor_period
    ticks = 150  # 0.3 s = 3 anchor periods
    for _ in range(ticks):
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    # the first tick has no solve to compare with yet: the lag runs over ticks - 1 updates (to within the micrometres
    # the IK's stance soles move while the CoM task shifts the control robot)
    expected = shift * (1 - np.exp(-(ticks - 1) * DT / T))
    np.testing.assert_allclose(sys.GetOutputPort("anchor_offset").Eval(ctx)[:2], expected, atol=1e-6)
    assert sys.GetOutputPort("anchor_offset").Eval(ctx)[2] == 0.0  # z is not anchored
    q = sys.GetOutputPort("q").Eval(ctx)
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    ik.set_q(q)
    for i, s in enumerate(FEET):  # the stance soles kept the (zero) shift they had when the run started in contact
        np.testing.assert_allclose(ik.frame_pose(f"{s}_sole")[0], t.foot_pose[i, :3], atol=1e-4)
    np.testing.assert_allclose(ik.com()[:2], t.com[:2] - expected, atol=1e-3)


def test_integrate_mode_tracks_the_com_integrated_from_the_st_acceleration(robot):
    """com_mode 'integrate': the CoM task's target is the ST's ddc^c integrated on the control robot from the start
    CoM (exact for a constant acceleration: c0 + a t^2 / 2, a t), the height taken from the target."""
    sys, ctx, t = _ik_block(robot, cfg=IkConfig(com_mode="integrate"))
    a = np.array([0.2, -0.1, 0.0])
    sys.GetInputPort("com_acc_command").FixValue(ctx, a)
    n = 50
    for _ in range(n):
        ctx.SetDiscreteState(sys.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().get_value())
    cmd = sys.GetOutputPort("com_command").Eval(ctx)
    time = n * DT
    np.testing.assert_allclose(cmd[:2], t.com[:2] + 0.5 * a[:2] * time**2, atol=1e-12)
    np.testing.assert_allclose(cmd[3:5], a[:2] * time, atol=1e-12)
    # and the control robot's CoM follows it (its velocity as feed-forward): within 10 um of the 1.1 mm it moved
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    ik.set_q(sys.GetOutputPort("q").Eval(ctx))
    np.testing.assert_allclose(ik.com()[:2], cmd[:2], atol=1e-5)


def test_the_base_task_rows_and_rotation_are_drakes(robot):
    """The base task takes the floating base's angular Jacobian as the constant [I 0] (its velocity is v[0:3], in
    world) and its rotation from q[0:4]: both Drake's at random configurations."""
    ik = WholeBodyIK(robot, IkConfig(), DT, robot.q_nominal)
    plant, W = robot.plant, robot.plant.world_frame()
    base = ik.task("base")
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = robot.q_nominal.copy()
        quat = rng.normal(size=4)
        q[:4] = quat / np.linalg.norm(quat)
        q[7:] += rng.normal(0.0, 0.2, q.size - 7)
        ik.set_q(q)
        frame = robot.base_body.body_frame()
        J = plant.CalcJacobianSpatialVelocity(ik.ctx, JacobianWrtVariable.kV, frame, np.zeros(3), W, W)
        np.testing.assert_array_equal(J[:3], base.J)
        np.testing.assert_allclose(np.array(BaseOrientationTask.rotation(q)),
                                   frame.CalcPoseInWorld(ik.ctx).rotation().matrix(), atol=1e-15)
