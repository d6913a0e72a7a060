"""A robot is data: ``models/<robot>.yaml`` and the URDF of an installed Python distribution. One module per
concern:

- ``model``: the model file found by name and validated, the URDF it names;
- ``urdf``: the URDF edited for Drake in memory and checked against the model (its mass, its effort limits);
- ``plant``: the robot in a MultibodyPlant (frames, sole contact, actuators), its floor, postures placed on it.

The nominal posture is solved by the whole-body IK (``lomanip.posture``); the scenario fields a robot fills are
``lomanip.resolve``'s.
"""

from lomanip.robot.model import DEFAULT_ROBOT, load_robot_model, model_key, robot_available, urdf_path
from lomanip.robot.plant import (Robot, add_floor, add_robot, add_sole_contact, ankles_in_soles, control_plant,
                                 effort_limit, floor_properties, nominal_configuration, pd_gains, place_on_floor,
                                 seed_joint_positions)
from lomanip.robot.urdf import robot_urdf_text, urdf_effort_limits, urdf_mass

__all__ = [
    "DEFAULT_ROBOT", "Robot", "add_floor", "add_robot", "add_sole_contact", "ankles_in_soles", "control_plant",
    "effort_limit", "floor_properties", "load_robot_model", "model_key", "nominal_configuration", "pd_gains",
    "place_on_floor", "robot_available", "robot_urdf_text", "seed_joint_positions", "urdf_effort_limits",
    "urdf_mass", "urdf_path",
]
