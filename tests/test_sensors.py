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
    est = loop.systems["est"]
    est_ctx = est.GetMyContextFromRoot(root)
    mass = loop.robot.mass
    for t in (1.0, 1.5, 2.0, 2.5):
        sim.AdvanceTo(t)
        forces = est.GetOutputPort("foot_forces").Eval(est_ctx)
        assert forces.sum() == pytest.approx(mass * GRAVITY, rel=0.01)
        fz, cop = contact_results_cop(loop.plant, plant_ctx)
        assert fz == pytest.approx(forces.sum(), rel=1e-6)
        assert np.linalg.norm(est.GetOutputPort("zmp").Eval(est_ctx) - cop) < 0.002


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
    est = loop.systems["est"]
    hands = est.GetOutputPort("hand_wrenches").Eval(est.GetMyContextFromRoot(root)).reshape(2, 9)
    # right hand: the world force as applied (the sampled reaction forces are one plant step older than the pose
    # used to rotate them into world: 1e-5 of relative error)
    np.testing.assert_allclose(hands[1, 6:9], f, rtol=1e-4)
    np.testing.assert_allclose(hands[1, 3:6], np.zeros(3), atol=1e-4)  # applied at the gripper point: no moment
    np.testing.assert_allclose(hands[0, 3:], np.zeros(6), atol=1e-9)  # nothing on the left hand
    # the sensor reading itself is in the sensor frame: its norm is the applied force's
    ft = loop.systems["ft"].GetOutputPort("right_hand").Eval(loop.systems["ft"].GetMyContextFromRoot(root))
    assert np.linalg.norm(ft[3:]) == pytest.approx(np.linalg.norm(f), rel=1e-9)
