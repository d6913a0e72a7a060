"""ForceTorqueSensor on the simulated JVRC-1: foot sensors against ContactResults, wrist sensors against a known load."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lomanip.config import load_scenario
from lomanip.diagram import build_closed_loop
from lomanip.dynamics import GRAVITY

STAND = "duration: 3.0\nplan: {footsteps: {kind: none}}\n"


def contact_results_cop(plant, plant_ctx):
    """Net CoP of the point contacts on the feet, from ContactResults (independent of the F/T chain)."""
    results = plant.get_contact_results_output_port().Eval(plant_ctx)
    fz, moment = 0.0, np.zeros(2)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        f = info.contact_force()  # on body B
        if plant.get_body(info.bodyA_index()).name() != "world":
            f = -f  # the force on the robot body
        fz += f[2]
        moment += f[2] * info.contact_point()[:2]
    return fz, moment / fz


def test_foot_sensors_weigh_the_robot_and_locate_the_zmp():
    loop = build_closed_loop(load_scenario(data=STAND))
    sim = Simulator(loop.diagram)
    sim.Initialize()
    root = sim.get_mutable_context()
    plant_ctx = loop.plant.GetMyContextFromRoot(root)
    mass = loop.robot.mass
    for t in (1.0, 1.5, 2.0, 2.5):
        sim.AdvanceTo(t)
        forces = loop.signal(root, "est", "foot_forces")
        assert forces.sum() == pytest.approx(mass * GRAVITY, rel=0.01)
        fz, cop = contact_results_cop(loop.plant, plant_ctx)
        assert fz == pytest.approx(forces.sum(), rel=1e-6)
        assert np.linalg.norm(loop.signal(root, "est", "zmp") - cop) < 0.002


def test_wrist_sensor_reads_the_load_on_the_hand():
    f = [12.0, -7.0, 25.0]
    cfg = load_scenario(data=STAND + f"""
sim:
  loads:
    - body: rhsensor
      point: [0.025, 0.0, -0.095]
      profile: {{levels: [{{time: 0.0, ramp: 0.0, force: {f}}}]}}
""")
    loop = build_closed_loop(cfg)
    sim = Simulator(loop.diagram)
    sim.Initialize()
    sim.AdvanceTo(1.0)
    root = sim.get_mutable_context()
    hands = loop.signal(root, "est", "hand_wrenches").reshape(2, 9)
    # right hand: the world force as applied (the sampled reaction forces are one plant step older than the pose
    # used to rotate them into world: 1e-5 of relative error)
    np.testing.assert_allclose(hands[1, 6:9], f, rtol=1e-4)
    np.testing.assert_allclose(hands[1, 3:6], np.zeros(3), atol=1e-4)  # applied at the gripper point: no moment
    np.testing.assert_allclose(hands[0, 3:], np.zeros(6), atol=1e-9)  # nothing on the left hand
    # the sensor reading itself is in the sensor frame: its norm is the applied force's
    ft = loop.signal(root, "ft", "right_hand")
    assert np.linalg.norm(ft[3:]) == pytest.approx(np.linalg.norm(f), rel=1e-9)


def test_sensor_convention_on_a_welded_link_reads_the_wrench_applied_beyond_it():
    """One link welded to the world through a sensor joint whose child frame Jc is offset and rotated on the link; a
    known wrench applied to the link at a point Q (gravity off). The reading, in Jc about its origin, is that wrench:
    force R_JcW F, moment R_JcW (p_JcQ x F + n) — what the environment applies on the robot through the sensor."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame, SpatialInertia
    from pydrake.systems.framework import DiagramBuilder

    from lomanip.profiles import Level, WrenchProfile
    from lomanip.systems.loads import WrenchLoads
    from lomanip.systems.block import as_block
    from lomanip.systems.sensors import ForceTorqueSensor

    b = DiagramBuilder()
    plant = b.AddSystem(MultibodyPlant(1e-3))
    link = plant.AddRigidBody("link", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    X_LJc = RigidTransform(RollPitchYaw(0.3, -0.2, 0.5), [0.05, -0.02, 0.1])
    jc = plant.AddFrame(FixedOffsetFrame("Jc", link.body_frame(), X_LJc))
    X_WJp = RigidTransform(RollPitchYaw(0.0, 0.1, -0.4), [0.2, 0.3, 1.0])
    joint = plant.WeldFrames(plant.world_frame(), jc, X_WJp)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    p_LQ = np.array([0.0, 0.08, -0.05])  # where the load acts, in the link frame
    F, n = np.array([3.0, -20.0, 7.0]), np.array([0.5, 1.0, -2.0])  # world frame
    loads = b.AddSystem(WrenchLoads([(link, p_LQ, WrenchProfile(levels=(Level(0.0, 0.0, F, n),)))], 1e-3, 1.0))
    b.Connect(loads.get_output_port(), plant.get_applied_spatial_force_input_port())
    sensor = b.AddSystem(as_block("sensor", ForceTorqueSensor(plant, {"s": joint})))
    b.Connect(plant.get_reaction_forces_output_port(), sensor.get_input_port())
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.01)
    ctx = sim.get_context()
    reading = sensor.GetOutputPort("s").Eval(sensor.GetMyContextFromRoot(ctx))
    pc = plant.GetMyContextFromRoot(ctx)
    X_WJc = jc.CalcPoseInWorld(pc)
    X_WL = link.EvalPoseInWorld(pc)
    np.testing.assert_allclose(X_WJc.GetAsMatrix4(), X_WJp.GetAsMatrix4(), atol=1e-12)  # welded where planned
    R_JcW = X_WJc.rotation().inverse().matrix()
    p_JcQ_W = X_WL.multiply(p_LQ) - X_WJc.translation()
    np.testing.assert_allclose(reading[3:], R_JcW @ F, atol=1e-9)
    np.testing.assert_allclose(reading[:3], R_JcW @ (np.cross(p_JcQ_W, F) + n), atol=1e-9)
