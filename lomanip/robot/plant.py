"""A humanoid in a Drake MultibodyPlant, built from its model data (``models/<robot>.yaml``) and its edited URDF
(``lomanip.robot.urdf``): the sole and gripper frames on the sensor links, the sole contact geometry, one JointActuator
with in-plant PD gains and an effort limit per 1-DOF joint; the floor; placing a posture on the floor.

The sole contact geometry sits on the foot sensor links and the hand loads act on the hand sensor links, so the welds'
reaction forces are the sole and hand wrenches (``systems/sensors.py``). Every 1-DOF joint gets the effort limit of
its URDF unless the model names the joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial, AddRigidHydroelasticProperties,
                              Box, ProximityProperties, Sphere)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, PdControllerGains

from lomanip.config.models import RobotModel
from lomanip.config.schema import ConfigError
from lomanip.layouts import FEET, HANDS
from lomanip.robot.urdf import robot_urdf_text, urdf_effort_limits


def ankles_in_soles(model: RobotModel) -> np.ndarray:
    """(2, 3) each ankle's position in its sole frame (left, right). The soles sit on the foot sensor links at
    ``sole_offset`` without rotation, and a foot sensor link's origin is at the ankle: the ankle is at -sole_offset."""
    return np.array([-np.asarray(model.feet[side].sole_offset, float) for side in FEET])


def effort_limit(model: RobotModel, joint: str, urdf: dict | None = None) -> float:
    """The actuator effort limit of ``joint``: the model's entry, else its "default", else the URDF's (``urdf``:
    the URDF's limits, default read from the model's URDF), else inf."""
    if joint in model.effort_limits:
        return float(model.effort_limits[joint])
    if "default" in model.effort_limits:
        return float(model.effort_limits["default"])
    return (urdf_effort_limits(model) if urdf is None else urdf).get(joint, math.inf)


def pd_gains(model: RobotModel, joint: str) -> list[float]:
    """[kp, kd] of ``joint``: the model's entry for the longest key contained in the joint's name (``arm_left_7``
    before ``arm``, whatever their order in the file), else its "default"."""
    keys = [k for k in model.pd_gains if k != "default" and k in joint]
    if keys:
        return model.pd_gains[max(keys, key=len)]
    return model.pd_gains.get("default", [1e4, 100.0])


# ---------------------------------------------------------------------------------------------------- the model
@dataclass
class Robot:
    """Handles of a humanoid in a MultibodyPlant (simulation or control plant)."""

    plant: object
    instance: object
    model: RobotModel
    sole_frames: dict
    gripper_frames: dict
    foot_bodies: dict
    hand_bodies: dict
    torso_frame: object
    base_body: object
    joint_names: list[str]  # actuated joints, in actuator order
    q_nominal: np.ndarray  # full robot q (floating base first)
    sensor_joints: dict  # 'left_foot', 'right_foot', 'left_hand', 'right_hand' -> WeldJoint

    @property
    def nq(self) -> int:
        return self.plant.num_positions(self.instance)

    @property
    def nv(self) -> int:
        return self.plant.num_velocities(self.instance)

    @property
    def mass(self) -> float:
        return sum(self.plant.get_body(b).default_mass() for b in self.plant.GetBodyIndices(self.instance))


def _sensor_weld(plant, body):
    for j in plant.GetJointIndices(body.model_instance()):
        joint = plant.get_joint(j)
        if joint.child_body().index() == body.index() and joint.num_velocities() == 0:
            return joint
    raise ConfigError(f"sensor link {body.name()!r} is not the child of a weld")


def add_robot(plant, model: RobotModel, contact: str | None = "point", friction: float = 1.0,
              gains: bool = True, stiffness: float | None = None, dissipation: float | None = None) -> Robot:
    """Add the robot of ``model`` to ``plant`` (before Finalize). ``contact``: 'point' (spheres on the soles),
    'hydroelastic' (a compliant box under each sole) or None (a kinematics-only control plant)."""
    parser = Parser(plant, "robot")
    (instance,) = parser.AddModelsFromString(robot_urdf_text(model), "urdf")
    sole_frames, foot_bodies, sensor_joints = {}, {}, {}
    for side in FEET:
        fm = model.feet[side]
        body = plant.GetBodyByName(fm.body, instance)
        foot_bodies[side] = body
        sole_frames[side] = plant.AddFrame(
            FixedOffsetFrame(f"{side}_sole", body.body_frame(), RigidTransform(np.asarray(fm.sole_offset, float)))
        )
        sensor_joints[f"{side}_foot"] = _sensor_weld(plant, body)
    gripper_frames, hand_bodies = {}, {}
    for side in HANDS:
        hm = model.hands[side]
        body = plant.GetBodyByName(hm.body, instance)
        hand_bodies[side] = body
        X = RigidTransform(RollPitchYaw(np.radians(hm.gripper_rpy_deg)), np.asarray(hm.gripper_offset, float))
        gripper_frames[side] = plant.AddFrame(FixedOffsetFrame(f"{side}_gripper", body.body_frame(), X))
        sensor_joints[f"{side}_hand"] = _sensor_weld(plant, body)
    sole_ids = []
    if contact is not None:
        sole_ids = add_sole_contact(plant, model, foot_bodies, contact, friction, stiffness, dissipation)
    joint_names = []
    urdf_limits = urdf_effort_limits(model)
    for j in plant.GetJointIndices(instance):
        joint = plant.get_joint(j)
        if joint.num_velocities() != 1:
            continue
        act = plant.AddJointActuator(f"{joint.name()}_act", joint, effort_limit(model, joint.name(), urdf_limits))
        if gains:
            kp, kd = pd_gains(model, joint.name())
            act.set_controller_gains(PdControllerGains(p=kp, d=kd))
        joint_names.append(joint.name())
    torso_frame = plant.GetBodyByName(model.torso, instance).body_frame()
    base_body = plant.GetBodyByName(model.floating_base, instance)
    robot = Robot(plant, instance, model, sole_frames, gripper_frames, foot_bodies, hand_bodies, torso_frame,
                  base_body, joint_names, np.zeros(0), sensor_joints)
    robot.sole_geometry_ids = sole_ids
    return robot


def add_sole_contact(plant, model: RobotModel, foot_bodies: dict, contact: str, friction: float,
                     stiffness: float | None = None, dissipation: float | None = None) -> list:
    """Register the soles' collision geometry; returns their GeometryIds."""
    mu = CoulombFriction(friction, friction)
    ids = []
    for side in FEET:
        body = foot_bodies[side]
        off = np.asarray(model.feet[side].sole_offset, float)
        props = ProximityProperties()
        if contact == "point":
            AddContactMaterial(dissipation=dissipation or None, point_stiffness=stiffness or None, friction=mu,
                               properties=props)
            r = model.sole_sphere_radius
            for i, (x, y) in enumerate(model.sole_contact_points):
                X = RigidTransform(off + np.array([x, y, r]))
                ids.append(plant.RegisterCollisionGeometry(body, X, Sphere(r), f"{side}_sole_{i}", props))
        elif contact == "hydroelastic":
            size = np.asarray(model.sole_box_size, float)
            AddContactMaterial(dissipation=None, point_stiffness=None, friction=mu, properties=props)
            AddCompliantHydroelasticProperties(resolution_hint=0.02, hydroelastic_modulus=5e6, properties=props)
            props.AddProperty("material", "hunt_crossley_dissipation", 10.0)
            X = RigidTransform(off + np.array([0.0, 0.0, size[2] / 2]))
            ids.append(plant.RegisterCollisionGeometry(body, X, Box(*size), f"{side}_sole_box", props))
        else:
            raise ValueError(f"robot contact must be 'point' or 'hydroelastic', got {contact!r}")
    return ids


def floor_properties(friction: float = 1.0, hydroelastic: bool = False):
    """Proximity properties of the robot's floor (and of terrain it stands on)."""
    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=None, friction=CoulombFriction(friction, friction),
                       properties=props)
    if hydroelastic:
        AddRigidHydroelasticProperties(resolution_hint=0.1, properties=props)
    return props


def add_floor(plant, friction: float = 1.0, hydroelastic: bool = False, name: str = "floor",
              box=(20.0, 20.0, 1.0), center=(0.0, 0.0)):
    """A flat floor (a box whose top face is z = 0) welded to the world; returns its GeometryId."""
    X = RigidTransform([center[0], center[1], -box[2] / 2])
    return plant.RegisterCollisionGeometry(plant.world_body(), X, Box(*box), name,
                                           floor_properties(friction, hydroelastic))


def seed_joint_positions(robot: Robot) -> dict[str, float]:
    """The model's posture seed in rad, for every actuated joint (0 where the model says nothing)."""
    return {name: math.radians(robot.model.nominal_posture_deg.get(name, 0.0)) for name in robot.joint_names}


def place_on_floor(robot: Robot, q: np.ndarray, midpoint=(0.0, 0.0, 0.0)) -> np.ndarray:
    """``q`` (robot positions, floating base first) moved rigidly so that the soles' midpoint is at ``midpoint``
    (x, y, yaw) on the floor z = 0, the base level as in ``q``."""
    plant = robot.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, robot.instance, q)
    X_WB0 = plant.GetFreeBodyPose(ctx, robot.base_body)
    mid = 0.5 * sum(robot.sole_frames[s].CalcPoseInWorld(ctx).translation() for s in FEET)
    X_MB = RigidTransform(-mid) @ X_WB0
    X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, midpoint[2]), [midpoint[0], midpoint[1], 0.0]) @ X_MB
    plant.SetFreeBodyPose(ctx, robot.base_body, X_WB)
    return plant.GetPositions(ctx, robot.instance).copy()


def nominal_configuration(robot: Robot, midpoint=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Robot positions (floating base first) of the nominal posture with the soles' midpoint at ``midpoint`` (x, y,
    yaw) on the floor z = 0."""
    return place_on_floor(robot, robot.q_nominal, midpoint)


def control_plant(model: RobotModel) -> Robot:
    """The robot alone in a continuous MultibodyPlant without SceneGraph: the controller's kinematic model (its
    ``q_nominal`` left empty: ``lomanip.posture.control_robot`` solves it)."""
    plant = MultibodyPlant(0.0)
    robot = add_robot(plant, model, contact=None, gains=False)
    plant.Finalize()
    return robot
