"""A robot's URDF edited for Drake, in memory, from its model data (``models/<robot>.yaml``).

The edits: every visual and collision geometry is dropped (Drake cannot collide most meshes of those formats, and the
soles get our own contact geometry), with sensor, material, transmission and Gazebo tags and Coulomb joint friction
(the plant has none); the ``drop_links`` are removed with the joints to them (so that ``floating_base`` is the root);
the joints named by ``weld_joints`` become fixed (fingers, grippers; their mimic tags go); and each foot and hand gets
its *sensor link*: a massless link welded where the model says (or the URDF's own, for JVRC-1's F/T sensor links).
The model is checked against the URDF on the way: a wrong field is a ConfigError naming the model file and the field.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET

from pydrake.common.yaml import yaml_load_typed

from lomanip.config.models import RobotModel
from lomanip.config.objects import check_inertia
from lomanip.config.schema import ConfigError
from lomanip.layouts import FEET, HANDS
from lomanip.robot.model import model_key, urdf_path

DROPPED_TAGS = ("sensor", "material", "transmission", "gazebo")


@functools.lru_cache(maxsize=None)
def _urdf_root(path: str):
    """The URDF file's root element; a ConfigError naming it when it is not readable XML."""
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"{path}: not a readable URDF ({' '.join(str(e).split())[:160]})") from None


def urdf_mass(model: RobotModel) -> float:
    """Total mass [kg] of the URDF's links after the model's edits, read without building a plant (once per model
    and process)."""
    return _mass_of(robot_urdf_text(model))


@functools.lru_cache(maxsize=None)
def _mass_of(urdf_text: str) -> float:
    return float(sum(float(m.get("value")) for m in ET.fromstring(urdf_text).iter("mass")))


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
    return _edited_urdf(model_key(model), getattr(model, "source", "the robot model"), str(urdf_path(model)))


@functools.lru_cache(maxsize=None)
def _edited_urdf(model_yaml: str, where: str, src: str) -> str:
    model = yaml_load_typed(schema=RobotModel, data=model_yaml)

    def bad(field: str, what: str):
        raise ConfigError(f"{where}: {field}: {what}")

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
    _check_masses(root, bad)
    return ET.tostring(root, encoding="unicode")


def _check_masses(root, bad) -> None:
    """Every link's mass finite and >= 0 and its inertia a body's (``check_inertia``, semi-definite allowed), and the
    robot's mass > 0 (the LIPM's mass: a robot of no mass has no ZMP)."""
    total = 0.0
    for link in root.findall("link"):
        inertia = link.find("inertial/inertia")
        if inertia is not None:
            try:
                values = [float(inertia.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
            except ValueError:
                bad("urdf", f"link {link.get('name')!r} of the URDF: its inertia is not six numbers")
            try:
                check_inertia(f"link {link.get('name')!r} of the URDF: its inertia", values, singular=True)
            except ConfigError as e:
                bad("urdf", str(e))
        mass = link.find("inertial/mass")
        if mass is None:
            continue
        try:
            value = float(mass.get("value"))
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value) or value < 0.0:
            bad("urdf", f"link {link.get('name')!r} of the URDF has the mass {mass.get('value')!r}: must be a "
                f"finite number >= 0 kg")
        total += value
    if total <= 0.0:
        bad("urdf", "the URDF's links have no mass in all (the robot's mass must be > 0 kg)")
