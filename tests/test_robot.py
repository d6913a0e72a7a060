"""A robot model as the plant sees it: actuators, their effort limits and PD gains from the URDF and the model data;
the nominal posture the IK solves from the data."""

import math

import pytest

from lomanip.posture import control_robot
from lomanip.robot import effort_limit, load_robot_model, urdf_effort_limits


@pytest.fixture(scope="module")
def robot():
    return control_robot()


def test_every_actuator_has_the_overlay_or_urdf_effort_limit(robot):
    plant, model = robot.plant, load_robot_model()
    urdf = urdf_effort_limits(model)
    assert len(robot.joint_names) == 32
    for i in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(i)
        name = act.joint().name()
        limit = act.effort_limit()
        assert math.isfinite(limit), name
        assert limit == model.effort_limits.get(name, urdf[name]), name
    assert plant.GetJointActuatorByName("R_KNEE_act").effort_limit() == 200.0
    assert plant.GetJointActuatorByName("NECK_Y_act").effort_limit() == urdf["NECK_Y"] == 100.0


def test_effort_limit_lookup_order():
    from lomanip.config import RobotModel

    urdf = urdf_effort_limits(load_robot_model())
    m = RobotModel(effort_limits={"R_KNEE": 150.0})
    assert effort_limit(m, "R_KNEE", urdf) == 150.0
    assert effort_limit(m, "L_KNEE", urdf) == urdf["L_KNEE"]
    assert effort_limit(RobotModel(effort_limits={"default": 50.0}), "L_KNEE", urdf) == 50.0
    assert effort_limit(RobotModel(), "NOT_A_JOINT", urdf) == math.inf
