"""The ``object:`` and ``floor:`` sections: the manipulated object (any kind: lomanip.objects) with its actual and
expected parameters, its planned motion and grasp; the floor regions it touches and their friction."""

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from lomanip.config.plan import T_MAX, X_MAX
from lomanip.config.schema import Section, mapping, model_name, num, require, rows, sections, vector

FRICTION_MAX = 2.0  # an effective object-floor coefficient above 2 is no floor
KIND_PATTERN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
DEFAULT_REGION = "floor"  # the one region of a floor with no regions given
MOTION_FIELDS = ("waypoints", "follow_distance", "offset", "force_ramp")  # of ObjectConfig: how the object moves
INERTIA_TOLERANCE = 1e-9  # relative: a flat plate's Izz = Ixx + Iyy holds up to rounding


def inertia_matrix(v) -> np.ndarray:
    """[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] -> the symmetric 3x3 matrix."""
    xx, yy, zz, xy, xz, yz = (float(a) for a in v)
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def check_inertia(path: str, v, singular: bool = False) -> None:
    """``v`` [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] is a body's inertia about its CoM: positive definite (``singular``:
    semi-definite, as a URDF's point masses and massless frames are), and its principal moments satisfy the triangle
    inequality (each at most the sum of the other two: Ixx + Iyy >= Izz and so on, as Ixx + Iyy - Izz = 2 sum m z^2),
    as Drake's SpatialInertia requires."""
    moments = np.linalg.eigvalsh(inertia_matrix(v))
    shown = ", ".join(f"{m:.4g}" for m in moments)
    if singular:
        require(moments[0] >= -INERTIA_TOLERANCE * max(moments[2], 0.0), path, f"must be positive semi-definite (its "
                f"principal moments [{shown}] kg m^2 must be >= 0)", v)
    else:
        require(moments[0] > 0.0, path, f"must be positive definite (its principal moments [{shown}] kg m^2 must "
                "all be > 0)", v)
    a, b, c = moments
    require(a + b >= c * (1.0 - INERTIA_TOLERANCE), path, f"must satisfy the triangle inequality (each principal "
            f"moment at most the sum of the other two, as Ixx + Iyy >= Izz): {a:.4g} + {b:.4g} < {c:.4g} kg m^2", v)


def changed_fields(value, default, path: str) -> list[str]:
    """The YAML paths (under ``path``) where ``value`` differs from ``default`` (sections compared field by
    field)."""
    if not (dataclasses.is_dataclass(value) and dataclasses.is_dataclass(default)):
        return [] if value == default else [path]
    return [q for f in dataclasses.fields(value)
            for q in changed_fields(getattr(value, f.name), getattr(default, f.name), f"{path}.{f.name}")]


@dataclass
class ObjectParamsConfig(Section):
    """Physical parameters of the object; a field left null takes the model's value (``object.actual``) or the actual
    value (``object.expected``). Which of them a kind uses, it declares (lomanip.objects.base); the others are
    refused."""

    mass: Optional[float] = num(None, 0.0, 1000.0, "kg", lo_open=True, optional=True)
    com: Optional[list[float]] = vector(None, -10.0, 10.0, "m", n=3, optional=True)  # in the object frame
    size: Optional[list[float]] = vector(None, 0.0, 10.0, "m", n=3, lo_open=True, optional=True)
    # about the CoM, in the object frame: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]; null: a solid box of ``size``
    inertia: Optional[list[float]] = vector(None, -1.0e3, 1.0e3, "kg m^2", n=6, optional=True)
    # effective object-floor friction coefficient; in ``actual``, it replaces every floor region's friction
    friction: Optional[float] = num(None, 0.0, FRICTION_MAX, optional=True)

    def check(self, path: str) -> None:
        if self.inertia is not None:
            check_inertia(f"{path}.inertia", self.inertia)


@dataclass
class GraspConfig(Section):
    """The compliant coupling (LinearBushingRollPitchYaw) of each gripper to its grasp point on the object."""

    force_stiffness: float = num(3000.0, 0.0, 1.0e6, "N/m")  # stiffer turns mm of step bobbing into tens of N
    force_damping: float = num(100.0, 0.0, 1.0e5, "N s/m")
    torque_stiffness: float = num(50.0, 0.0, 1.0e5, "N m/rad")
    torque_damping: float = num(1.0, 0.0, 1.0e4, "N m s/rad")


@dataclass
class ObjectConfig(Section):
    """The manipulated object. ``kind`` names its module (lomanip.objects: 'cart', 'box', ...; 'none': no object),
    ``model`` its data in models/ ("": the kind's default). ``actual`` (the simulated object) and ``expected`` (what the
    controller plans with) parameters differ where the controller's model is wrong: their difference is the force
    error the stabilizer compensates. ``params``: the
    kind's own numbers (its module documents them).

    How it moves, by kind: an object the robot follows (a cart) goes through ``waypoints`` [t, x, y, yaw_deg] and the
    feet stay ``follow_distance`` behind it; a carried object (a box) keeps the pose ``offset`` [x, y, z, roll, pitch,
    yaw_deg] in the plan's feet-midpoint frame while the robot walks its ``plan.footsteps``. The planned hand wrenches
    are ramped in over ``force_ramp`` seconds where the kind says so."""

    kind: str = "none"
    model: str = model_name("", optional=True)
    actual: ObjectParamsConfig = field(default_factory=ObjectParamsConfig)
    expected: ObjectParamsConfig = field(default_factory=ObjectParamsConfig)
    params: dict[str, float] = mapping(num(0.0, -1.0e6, 1.0e6), max_items=100)
    waypoints: list[list[float]] = rows([], 4, (0.0, -X_MAX, -X_MAX, -720.0), (T_MAX, X_MAX, X_MAX, 720.0),
                                        ("s", "m", "m", "deg"), max_rows=1000)
    follow_distance: float = num(0.65, 0.0, 5.0, "m", lo_open=True)
    offset: list[float] = vector([0.3, 0.0, 1.0, 0.0, 0.0, 0.0], (-2.0, -2.0, -2.0, -180.0, -180.0, -180.0),
                                 (2.0, 2.0, 3.0, 180.0, 180.0, 180.0), ("m", "m", "m", "deg", "deg", "deg"))
    force_ramp: float = num(1.0, 0.0, 600.0, "s")
    grasp: GraspConfig = field(default_factory=GraspConfig)

    def check(self, path: str) -> None:
        require(bool(KIND_PATTERN.match(self.kind)), f"{path}.kind", "must be a kind's name (letters, digits, _)",
                self.kind)
        for i in range(1, len(self.waypoints)):
            require(self.waypoints[i][0] > self.waypoints[i - 1][0], f"{path}.waypoints[{i}][0]",
                    f"times must increase (the previous waypoint is at {self.waypoints[i - 1][0]:g} s)",
                    self.waypoints[i][0])


@dataclass
class FloorRegionConfig(Section):
    """A rectangle of floor (centre xy, size xy) under the object with the *effective* object-floor friction
    coefficient (what the object feels; the region's own coefficient is derived with Drake's combination rule)."""

    name: str = ""
    center: list[float] = vector([0.0, 0.0], -X_MAX, X_MAX, "m")
    size: list[float] = vector([1.0, 1.0], 0.0, 2 * X_MAX, "m", lo_open=True)
    friction: float = num(0.1, 0.0, FRICTION_MAX, lo_open=True, hi_open=True)


@dataclass
class FrictionChangeConfig(Section):
    """At ``time``, region ``region``'s effective friction becomes ``friction`` (unexpected friction)."""

    time: float = num(0.0, 0.0, T_MAX, "s")
    region: str = ""
    friction: float = num(0.1, 0.0, FRICTION_MAX, lo_open=True, hi_open=True)


@dataclass
class TerrainConfig(Section):
    """A piece of floor above z = 0, in the plant only (the controller keeps planning on flat ground): a slab of
    ``size`` (xy, along and across ``direction_deg``) whose top passes ``height`` above ``center`` and rises by
    ``slope_deg`` along ``direction_deg`` (a step when the slope is 0). Both the robot's soles and the object's
    contacts touch it; for the object it has the friction of the floor region under its centre."""

    name: str = ""
    center: list[float] = vector([0.0, 0.0], -X_MAX, X_MAX, "m")
    size: list[float] = vector([1.0, 1.0], 0.0, 100.0, "m", lo_open=True)
    height: float = num(0.0, 0.0, 0.2, "m")
    slope_deg: float = num(0.0, -15.0, 15.0, "deg")
    direction_deg: float = num(0.0, -360.0, 360.0, "deg")


@dataclass
class FloorConfig(Section):
    """The floor: ``regions`` an object slides or rolls on, with their effective friction (none: one region named
    'floor' under the whole scene, with the object's actual friction), ``friction_changes`` during the run, and
    ``terrain``: steps and slopes above z = 0 that the robot and the object both stand on (the plant's only). The
    robot's own floor is ``sim.floor_friction``."""

    regions: list[FloorRegionConfig] = sections(max_items=100)
    friction_changes: list[FrictionChangeConfig] = sections(max_items=1000)
    terrain: list[TerrainConfig] = sections(max_items=100)

    def check(self, path: str) -> None:
        pieces: set[str] = set()
        for i, piece in enumerate(self.terrain):
            require(bool(piece.name) and piece.name not in pieces, f"{path}.terrain[{i}].name",
                    "must be a unique non-empty name", piece.name)
            pieces.add(piece.name)
        names: set[str] = set() if self.regions else {DEFAULT_REGION}
        for i, r in enumerate(self.regions):
            require(bool(r.name) and r.name not in names, f"{path}.regions[{i}].name",
                    "must be a unique non-empty name", r.name)
            names.add(r.name)
        for i, ch in enumerate(self.friction_changes):
            require(ch.region in names, f"{path}.friction_changes[{i}].region",
                    f"must name a region of {sorted(names)}", ch.region)
