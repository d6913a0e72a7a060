"""A humanoid from its data: ``models/<robot>.yaml`` (``RobotModel``) and the URDF of an installed Python
distribution, edited in memory for Drake (never copied into this repository).

The edits, all from the model data: every visual and collision geometry is dropped (Drake cannot collide most meshes
of those formats, and the soles get our own contact geometry), with sensor, material, transmission and Gazebo tags;
the ``drop_links`` are removed with the joints to them (so that ``floating_base`` is the root); the joints named by
``weld_joints`` become fixed (fingers, grippers; their mimic tags go); and each foot and hand gets its *sensor link*:
a massless link welded where the model says (or the URDF's own, for JVRC-1's F/T sensor links). The sole contact
geometry sits on the foot sensor links and the hand loads act on the hand sensor links, so the welds' reaction forces
are the sole and hand wrenches (``systems/sensors.py``). Every other 1-DOF joint gets a JointActuator with in-plant
PD gains and the effort limit of its URDF (unless the model names the joint). The nominal posture is solved by the
whole-body IK from the model's seed (``posture.py``).
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lomanip.config.loading import load_model
from lomanip.config.models import RobotModel
from lomanip.config.schema import ConfigError

FEET = ("left", "right")
HANDS = ("left", "right")
DROPPED_TAGS = ("sensor", "material", "transmission", "gazebo")
DEFAULT_ROBOT = "jvrc1"  # the robot of a scenario whose robot.name is ""


@functools.lru_cache(maxsize=None)
def load_robot_model(name: str = "") -> RobotModel:
    """models/<name>.yaml ("": the default robot's), validated (ConfigError naming the file and the field); a model
    file that is not a robot's (an object's: no ``urdf:``) is a ConfigError saying so."""
    import yaml

    from lomanip.config.paths import MODELS_DIR

    name = name or DEFAULT_ROBOT
    path = MODELS_DIR / f"{name}.yaml"
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        data = None  # load_model says what is wrong
    if isinstance(data, dict) and "urdf" not in data:
        raise ConfigError(f"{name!r} is not a robot model: models/{name}.yaml has no urdf section")
    model = load_model(RobotModel, name)
    model.source = f"models/{name}.yaml"  # for the messages of the URDF checks (not a field: not in the cache key)
    return model


def _robot_fields(cfg, stand) -> tuple:
    """(section of ``cfg``, field, the robot model's value) of every scenario field a robot model fills."""
    limits = cfg.plan.footsteps.limits
    return ((cfg.plan, "com_height", stand.com_height),
            (limits, "nominal_width", stand.feet_width),
            (limits, "min_width", stand.min_feet_width),
            (cfg.plan.footsteps, "zmp_inward_offset", stand.zmp_inward_offset),
            (cfg.robot, "sole_half_length", stand.sole_half_length),
            (cfg.robot, "sole_half_width", stand.sole_half_width),
            (cfg.sim, "fall_height", stand.fall_height))


def _scenario_robot(name: str) -> RobotModel:
    try:
        return load_robot_model(name)
    except ConfigError as e:
        raise ConfigError(f"robot.name: {e}") from None


def resolve_robot_defaults(cfg) -> None:
    """The scenario's robot-dependent fields left empty take the robot model's values, in place: the robot's name
    ("": the default robot), and from its ``standing`` the CoM height, the step limits' feet widths, the ZMP's inward
    offset, the soles' CoP region and the fall height. The resolved config says which values the run used; it is
    validated again (the rules between fields name them)."""
    cfg.robot.name = cfg.robot.name or DEFAULT_ROBOT
    for section, name, value in _robot_fields(cfg, _scenario_robot(cfg.robot.name).standing):
        if getattr(section, name) is None:
            setattr(section, name, value)
    cfg.validate()


def release_robot_defaults(cfg, old_name: str) -> None:
    """Before ``cfg`` (resolved for the robot ``old_name``) moves to another robot: the fields that hold the old
    robot model's values, and ``st.zmp_lag_rho`` if it is the old model's at ``pg.dt``, are emptied again, so that
    they take the new robot's (a field set to anything else keeps its value)."""
    old = _scenario_robot(old_name or DEFAULT_ROBOT)
    for section, name, value in _robot_fields(cfg, old.standing):
        if getattr(section, name) == value:
            setattr(section, name, None)
    if old.zmp_lag and cfg.st.zmp_lag_rho == old.zmp_lag_rho(cfg.pg.dt):
        cfg.st.zmp_lag_rho = 0.0


def urdf_path(model: RobotModel) -> Path:
    """The robot's URDF in its installed distribution; a ConfigError saying what to install when it is absent."""
    import importlib.metadata

    src = model.urdf
    install = f"pip install -e '.[{src.extra}]'" if src.extra else f"pip install {src.distribution}"
    try:
        dist = importlib.metadata.distribution(src.distribution)
    except importlib.metadata.PackageNotFoundError:
        raise ConfigError(f"robot {model.description or src.path!r} needs the Python package {src.distribution}, "
                          f"which is not installed: {install}") from None
    path = Path(str(dist.locate_file(src.path)))
    if not path.is_file():
        raise ConfigError(f"{src.distribution} {dist.version} has no {src.path} (urdf.path of the robot model)")
    return path


def robot_available(name: str) -> bool:
    """Whether models/<name>.yaml's URDF is installed (for the tests that skip without it)."""
    try:
        urdf_path(load_robot_model(name))
    except ConfigError:
        return False
    return True


@functools.lru_cache(maxsize=None)
def _urdf_root(path: str):
    return ET.parse(path).getroot()


def urdf_mass(model: RobotModel) -> float:
    """Total mass [kg] of the URDF's links after the model's edits, read without building a plant."""
    root = ET.fromstring(robot_urdf_text(model))
    return float(sum(float(m.get("value")) for m in root.iter("mass")))


def urdf_effort_limits(model: RobotModel) -> dict:
    """Each joint's ``<limit effort>`` [N m] in the URDF (Drake's parser keeps no effort limit on joints)."""
    out = {}
    for j in _urdf_root(str(urdf_path(model))).findall("joint"):
        lim = j.find("limit")
        if lim is not None and lim.get("effort") is not None:
            out[j.get("name")] = float(lim.get("effort"))
    return out


def robot_urdf_text(model: RobotModel) -> str:
    """The robot's URDF edited for Drake (see the module docstring), its links and joints checked against the model
    (ConfigError naming the model file and the field)."""
    return _edited_urdf(load_robot_model_key(model), getattr(model, "source", "the robot model"))


def load_robot_model_key(model: RobotModel) -> str:
    """A hashable key of the model for the caches: its YAML."""
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(model)


@functools.lru_cache(maxsize=None)
def _edited_urdf(model_yaml: str, where: str) -> str:
    from pydrake.common.yaml import yaml_load_typed

    model = yaml_load_typed(schema=RobotModel, data=model_yaml)

    def bad(field: str, what: str):
        raise ConfigError(f"{where}: {field}: {what}")

    src = str(urdf_path(model))
    root = ET.fromstring(ET.tostring(_urdf_root(src)))
    links = {link.get("name"): link for link in root.findall("link")}
    for link in links.values():
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    for tag in DROPPED_TAGS:
        for el in root.findall(tag):
            root.remove(el)
    for el in root.iter("dynamics"):
        el.attrib.pop("friction", None)  # Coulomb joint friction: MultibodyPlant has none (and warns)
    for name in model.drop_links:
        if name not in links:
            bad("drop_links", f"the URDF has no link {name!r}")
        root.remove(links.pop(name))
        for j in list(root.findall("joint")):
            if name in (j.find("parent").get("link"), j.find("child").get("link")):
                root.remove(j)
    joints = [j.get("name", "") for j in root.findall("joint")]
    for i, key in enumerate(model.weld_joints):
        if not any(key in j for j in joints):
            bad(f"weld_joints[{i}]", f"{key!r} is in no joint's name")
    for j in root.findall("joint"):
        mimic = j.find("mimic")
        if any(k in j.get("name", "") for k in model.weld_joints):
            j.set("type", "fixed")
            for tag in ("mimic", "limit", "axis", "dynamics", "safety_controller", "calibration"):
                for el in j.findall(tag):
                    j.remove(el)
        elif mimic is not None:
            bad("weld_joints", f"joint {j.get('name')!r} mimics another: weld it (name a part of it here)")
    children = {j.find("child").get("link") for j in root.findall("joint")}
    roots = sorted(set(links) - children)
    if model.floating_base not in links:
        bad("floating_base", f"the URDF has no link {model.floating_base!r}")
    if roots != [model.floating_base]:
        bad("floating_base", f"must be the URDF's only root link once drop_links are removed; the roots are {roots}")
    if model.torso not in links:
        bad("torso", f"the URDF has no link {model.torso!r}")
    movable = [j.get("name") for j in root.findall("joint") if j.get("type") not in ("fixed", "floating")]
    for field, keys, exact in (("effort_limits", model.effort_limits, True),
                               ("nominal_posture_deg", model.nominal_posture_deg, True),
                               ("pd_gains", model.pd_gains, False), ("solve_joints", model.solve_joints, False)):
        for key in keys:
            if key != "default" and not any((key == j) if exact else (key in j) for j in movable):
                what = f"{key!r} is no actuated joint" if exact else f"{key!r} is in no actuated joint's name"
                bad(f"{field}.{key}" if isinstance(keys, dict) else field, what)
    for part_name, part in [(f"feet.{s}", model.feet[s]) for s in FEET] + [(f"hands.{s}", model.hands[s]) for s in HANDS]:
        if not part.parent:
            if part.body not in links:
                bad(f"{part_name}.body", f"the URDF has no link {part.body!r} (set parent to add it)")
            continue
        if part.parent not in links:
            bad(f"{part_name}.parent", f"the URDF has no link {part.parent!r}")
        if part.body in links:
            bad(f"{part_name}.body", f"the URDF has a link {part.body!r} already: name the added sensor link anew")
        links[part.body] = ET.SubElement(root, "link", name=part.body)
        joint = ET.SubElement(root, "joint", name=f"{part.body}_JOINT", type="fixed")
        rpy = " ".join(f"{math.radians(a):.12g}" for a in part.rpy_deg)
        ET.SubElement(joint, "origin", xyz=" ".join(f"{x:.12g}" for x in part.xyz), rpy=rpy)
        ET.SubElement(joint, "parent", link=part.parent)
        ET.SubElement(joint, "child", link=part.body)
    return ET.tostring(root, encoding="unicode")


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
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.tree import FixedOffsetFrame, PdControllerGains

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
    from pydrake.geometry import AddCompliantHydroelasticProperties, AddContactMaterial, Box, ProximityProperties, \
        Sphere
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import CoulombFriction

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
    from pydrake.geometry import AddContactMaterial, AddRigidHydroelasticProperties, ProximityProperties
    from pydrake.multibody.plant import CoulombFriction

    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=None, friction=CoulombFriction(friction, friction),
                       properties=props)
    if hydroelastic:
        AddRigidHydroelasticProperties(resolution_hint=0.1, properties=props)
    return props


def add_floor(plant, friction: float = 1.0, hydroelastic: bool = False, name: str = "floor",
              box=(20.0, 20.0, 1.0), center=(0.0, 0.0)):
    """A flat floor (a box whose top face is z = 0) welded to the world; returns its GeometryId."""
    from pydrake.geometry import Box
    from pydrake.math import RigidTransform

    X = RigidTransform([center[0], center[1], -box[2] / 2])
    return plant.RegisterCollisionGeometry(plant.world_body(), X, Box(*box), name,
                                           floor_properties(friction, hydroelastic))


def seed_joint_positions(robot: Robot) -> dict[str, float]:
    """The model's posture seed in rad, for every actuated joint (0 where the model says nothing)."""
    return {name: math.radians(robot.model.nominal_posture_deg.get(name, 0.0)) for name in robot.joint_names}


def place_on_floor(robot: Robot, q: np.ndarray, midpoint=(0.0, 0.0, 0.0)) -> np.ndarray:
    """``q`` (robot positions, floating base first) moved rigidly so that the soles' midpoint is at ``midpoint``
    (x, y, yaw) on the floor z = 0, the base level as in ``q``."""
    from pydrake.math import RigidTransform, RollPitchYaw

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


def control_robot(model: RobotModel | None = None) -> Robot:
    """The robot alone in a continuous MultibodyPlant without SceneGraph: the controller's kinematic model, with its
    nominal posture (solved once per model and process)."""
    from pydrake.multibody.plant import MultibodyPlant

    from lomanip.posture import solved_posture

    model = model or load_robot_model()
    plant = MultibodyPlant(0.0)
    robot = add_robot(plant, model, contact=None, gains=False)
    plant.Finalize()
    robot.q_nominal = solved_posture(robot)
    return robot
