"""StateEstimator for known robot state and F/T readings."""

import numpy as np
import pytest

from lomanip.dynamics import GRAVITY, omega, wrench_zmp, zmp_scale_offset_arrays
from lomanip.posture import control_robot
from lomanip.spatial import cross3
from lomanip.systems.block import as_block
from lomanip.systems.estimator import StateEstimator

W = omega(0.825)


@pytest.fixture(scope="module")
def model():
    robot = control_robot()
    est = as_block("est", StateEstimator(robot, W))
    rng = np.random.default_rng(0)
    q = robot.q_nominal.copy()
    v = np.zeros(robot.plant.num_velocities())
    v[3:6] = [0.1, -0.05, 0.0]  # base translating
    v[6:] = rng.normal(0, 0.1, v.size - 6)
    return robot, est, q, v


@pytest.fixture
def setup(model):
    """A fresh context per test, every input fixed (feet 300 N each at the sensor, hands unloaded)."""
    robot, est, q, v = model
    ctx = est.CreateDefaultContext()
    est.GetInputPort("robot_state").FixValue(ctx, np.concatenate([q, v]))
    for side in ("left", "right"):
        est.GetInputPort(f"{side}_foot_ft").FixValue(ctx, [0, 0, 0, 0, 0, 300])
        est.GetInputPort(f"{side}_hand_ft").FixValue(ctx, np.zeros(6))
    return robot, est, ctx, q, v


def test_com_and_dcm(setup):
    robot, est, ctx, q, v = setup
    plant = robot.plant
    pc = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(pc, np.concatenate([q, v]))
    com = plant.CalcCenterOfMassPositionInWorld(pc)
    vel = plant.CalcCenterOfMassTranslationalVelocityInWorld(pc)
    np.testing.assert_allclose(est.GetOutputPort("com").Eval(ctx), com, atol=1e-12)
    np.testing.assert_allclose(est.GetOutputPort("com_vel").Eval(ctx), vel, atol=1e-12)
    np.testing.assert_allclose(est.GetOutputPort("dcm").Eval(ctx), com[:2] + vel[:2] / W, atol=1e-12)  # (6)


def test_foot_wrenches_cops_and_net_zmp(setup):
    robot, est, ctx, q, v = setup
    plant = robot.plant
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, q)
    # sensor readings (sensor frame, about the ankle): a vertical force at a known point of each sole
    readings, world = {}, []
    for side, cop_local, fz in (("left", np.array([0.02, -0.01]), 400.0), ("right", np.array([-0.03, 0.015]), 212.0)):
        off = np.asarray(robot.model.feet[side].sole_offset)
        f = np.array([0.0, 0.0, fz])
        r = off + np.array([cop_local[0], cop_local[1], 0.0])  # point of application in the sensor frame
        readings[side] = np.concatenate([cross3(r, f), f])
        est.GetInputPort(f"{side}_foot_ft").FixValue(ctx, readings[side])
        X = robot.foot_bodies[side].body_frame().CalcPoseInWorld(pc)
        world.append((X.rotation().matrix() @ f, X.multiply(r)))
        sole = est.GetOutputPort(f"{side}_foot_wrench_sole").Eval(ctx)
        np.testing.assert_allclose([-sole[1] / sole[5], sole[0] / sole[5]], cop_local, atol=1e-12)
        np.testing.assert_allclose(est.GetOutputPort(f"{side}_cop").Eval(ctx), X.multiply(r)[:2], atol=1e-9)
    f_net = sum(fw for fw, _ in world)
    n_net = sum(np.cross(p, fw) for fw, p in world)
    np.testing.assert_allclose(est.GetOutputPort("zmp").Eval(ctx), wrench_zmp(n_net, f_net), atol=1e-9)
    np.testing.assert_allclose(est.GetOutputPort("foot_forces").Eval(ctx), [400.0, 212.0], atol=1e-9)


def test_hand_wrenches_in_world_and_gamma(setup):
    robot, est, ctx, q, v = setup
    plant = robot.plant
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, q)
    rng = np.random.default_rng(1)
    expected = np.zeros((2, 9))
    for i, side in enumerate(("left", "right")):
        ft = rng.normal(0, 10, 6)
        est.GetInputPort(f"{side}_hand_ft").FixValue(ctx, ft)
        X = robot.hand_bodies[side].body_frame().CalcPoseInWorld(pc)
        R = X.rotation().matrix()
        g = robot.gripper_frames[side].CalcPoseInWorld(pc).translation()
        off = np.asarray(robot.model.hands[side].gripper_offset)
        expected[i] = np.concatenate([g, R @ (ft[:3] - np.cross(off, ft[3:])), R @ ft[3:]])
    hands = est.GetOutputPort("hand_wrenches").Eval(ctx).reshape(2, 9)
    np.testing.assert_allclose(hands, expected, atol=1e-9)
    kappa, gamma = zmp_scale_offset_arrays(robot.mass, expected[:, :3], expected[:, 6:], expected[:, 3:6], 0.0)
    assert est.GetOutputPort("kappa").Eval(ctx)[0] == pytest.approx(kappa)
    np.testing.assert_allclose(est.GetOutputPort("gamma").Eval(ctx), gamma, atol=1e-12)
    assert robot.mass * GRAVITY == pytest.approx(62.4 * GRAVITY)


def test_a_foot_carrying_less_than_10_N_is_left_out_of_the_zmp(setup):
    """A barely touching foot's CoP is noise: the ZMP is the loaded foot's CoP; with no foot loaded (both in the air),
    the ZMP output falls back to the CoM's ground projection."""
    robot, est, ctx, q, v = setup
    plant = robot.plant
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, q)
    off = np.asarray(robot.model.feet["left"].sole_offset)
    f = np.array([0.0, 0.0, 600.0])
    r = off + np.array([0.03, 0.01, 0.0])
    est.GetInputPort("left_foot_ft").FixValue(ctx, np.concatenate([cross3(r, f), f]))
    # the right foot: 5 N at its toe, 10 cm ahead of the sole centre
    off_r = np.asarray(robot.model.feet["right"].sole_offset)
    f_r = np.array([0.0, 0.0, 5.0])
    est.GetInputPort("right_foot_ft").FixValue(ctx, np.concatenate([cross3(off_r + [0.1, 0.0, 0.0], f_r), f_r]))
    left_cop = est.GetOutputPort("left_cop").Eval(ctx)
    np.testing.assert_allclose(est.GetOutputPort("zmp").Eval(ctx), left_cop, atol=1e-12)
    X_r = robot.foot_bodies["right"].body_frame().CalcPoseInWorld(pc)
    np.testing.assert_allclose(est.GetOutputPort("right_cop").Eval(ctx), X_r.multiply(off_r)[:2], atol=1e-12)
    for side in ("left", "right"):
        est.GetInputPort(f"{side}_foot_ft").FixValue(ctx, [0, 0, 0, 0, 0, 5.0])
    np.testing.assert_allclose(est.GetOutputPort("zmp").Eval(ctx), est.GetOutputPort("com").Eval(ctx)[:2], atol=1e-12)
