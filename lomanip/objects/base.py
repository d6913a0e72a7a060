"""The interface of a manipulated object: what the builder, the reference plan and the metrics ask of it, whatever its
kind.

A kind is a subclass of ``ManipulatedObject`` registered under a name (``lomanip.objects.register``). From the
scenario's ``object:`` section and its model data it answers:

- planning (pure numpy, from the *expected* parameters): where the feet start and, for an object the robot follows,
  the footsteps; the object's planned pose over time (given the plan's walking frame); its grasp points; the planned
  wrench on each hand that holds it, which goes into the PG's ext-ZMP;
- the plant (Drake, from the *actual* parameters): its bodies, inertia and contact geometry; the grasp (a
  LinearBushingRollPitchYaw per hand by default); whether it touches the floor regions (then the floor is built for it);
- results: metrics of its own beyond the generic ones (lomanip.metrics.object_metrics), from the log alone.

Every field a scenario gives takes effect or is refused, checked here once for every kind: a kind declares the
``object.actual`` / ``object.expected`` parameters (``actual_fields``, ``expected_fields``) and the motion fields
(``motion_fields``: waypoints, follow_distance, offset, force_ramp) it uses, and the others are errors naming them;
``object.params`` are the kind's ``params_schema`` (``params_from_model`` exposes numbers of its model file, which
the params then replace, for the plan and the plant alike). Then the physics of what it was given: the grasp
couplings must be stable on the held body at ``sim.time_step`` (``grasp_stability``), and an object resting on the
floor must have a floor region (or terrain) under each of its floor contacts along its planned motion.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from lomanip.config.loading import load_model
from lomanip.config.objects import MOTION_FIELDS, ObjectConfig, ObjectParamsConfig, inertia_matrix
from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError, Section, require, section_data
from lomanip.layouts import HANDS
from lomanip.objects.floor import regions_of, supported, world_points
from lomanip.objects.planning import WaypointTrajectory, follow_footsteps, follow_midpoint, planar_to_pose, yaw_of_deg


@dataclass(frozen=True)
class ObjectParams:
    """Resolved physical parameters (actual or expected)."""

    mass: float
    com: np.ndarray  # (3,) in the object frame
    size: np.ndarray  # (3,)
    inertia: np.ndarray | None  # (6,) [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the CoM; None: a solid box of ``size``
    friction: float | None  # effective object-floor coefficient


@dataclass
class PlantHandles:
    """What ``add_to_plant`` made: the model instance, the body the hands hold (and whose pose is logged), the
    geometries that touch the floor regions."""

    instance: object
    body: object
    floor_contacts: list = dataclasses.field(default_factory=list)


PARAM_FIELDS = tuple(f.name for f in dataclasses.fields(ObjectParamsConfig))  # mass, com, size, inertia, friction
# h^2 k / m + 2 h c / m < 4 is where an explicit (symplectic Euler) spring-damper on a mass m diverges; half as margin
GRASP_STABILITY_LIMIT = 2.0
SUPPORT_CHECK_DT = 0.1  # s: the planned motion's sampling for the floor under the object


def params_from_model(model_schema, *names: str, doc: str = ""):
    """A Section for ``object.params`` made of the model schema's numbers ``names``: each optional (null: the model
    file's value), with the model's range; ``ManipulatedObject`` puts the ones given into the model."""
    fields = {f.name: f for f in dataclasses.fields(model_schema)}
    spec = [(n, Optional[float], dataclasses.field(default=None, metadata={**fields[n].metadata, "optional": True}))
            for n in names]
    cls = dataclasses.make_dataclass(f"{model_schema.__name__}Params", spec, bases=(Section,))
    cls.__module__ = model_schema.__module__
    cls.__doc__ = doc or f"Numbers of {model_schema.__name__} a scenario may set in object.params: {list(names)}."
    return cls


GRASP_SURFACE_TOLERANCE = 0.02  # m: a grasp point this close to the object's surface is on it (a gripper's half width)


def box_excess(points, center, size) -> np.ndarray:
    """(K,) how far each point (K, 3) lies outside the box ``center``, ``size`` (along the object frame's axes):
    max_i |p_i - c_i| - s_i / 2; negative inside, 0 on its surface."""
    d = np.abs(np.asarray(points, float).reshape(-1, 3) - np.asarray(center, float)) - 0.5 * np.asarray(size, float)
    return d.max(axis=1)


def shown(v) -> str:
    """A vector for a message: [0.3, 1e-09, 0.2]."""
    return "[" + ", ".join(f"{float(x):.4g}" for x in np.ravel(v)) + "]"


def require_inside(path: str, points, center, size, what: str, margin: float = 0.0) -> None:
    """Each point lies inside the box ``center``, ``size`` (within ``margin``); else a ConfigError at ``path``."""
    excess = box_excess(points, center, size)
    i = int(np.argmax(excess))
    require(excess[i] <= margin, path, f"{what}: point {i} {shown(points[i])} is {excess[i]:.3f} m outside the "
            f"{shown(size)} m box at {shown(center)}")


def central_inertia(params: ObjectParams) -> np.ndarray:
    """The 3x3 rotational inertia about the CoM: the given one, or a solid box of ``size``."""
    if params.inertia is not None:
        return inertia_matrix(params.inertia)
    x, y, z = params.size
    return params.mass / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def grasp_stability(mass: float, com: np.ndarray, inertia: np.ndarray, points, grasp, h: float) -> tuple[float, bool]:
    """How close the grasp couplings (``grasp``: lomanip.config.objects.GraspConfig, a LinearBushingRollPitchYaw per
    point of ``points``, each in the held body's frame) come to diverging on the held body (``mass``, ``com``,
    ``inertia`` about it) at the time step ``h``: the largest eigenvalue of M^-1 (h^2 K + 2 h C), K and C their
    stiffness and damping at the CoM. The plant applies force elements explicitly, so a spring-damper on a mass
    diverges above 4 (h^2 k / m + 2 h c / m, symplectic Euler); the second value: whether that mode is mostly a
    rotation (its inertia is too small) rather than a translation (its mass)."""
    K, C = np.zeros((6, 6)), np.zeros((6, 6))
    eye = np.eye(3)
    for point in points:
        X = _skew(np.asarray(point, float) - np.asarray(com, float))
        for out, lin, rot in ((K, grasp.force_stiffness, grasp.torque_stiffness),
                              (C, grasp.force_damping, grasp.torque_damping)):
            out += np.block([[lin * eye, -lin * X], [lin * X, rot * eye - lin * X @ X]])
    M = np.zeros((6, 6))
    M[:3, :3], M[3:, 3:] = mass * eye, inertia
    L_inv = np.linalg.inv(np.linalg.cholesky(M))
    values, vectors = np.linalg.eigh(L_inv @ (h * h * K + 2.0 * h * C) @ L_inv.T)
    mode = L_inv.T @ vectors[:, -1]
    return float(values[-1]), bool(np.sum(mode[3:] ** 2) > np.sum(mode[:3] ** 2))


def with_overrides(base: ObjectParams, override: ObjectParamsConfig) -> ObjectParams:
    """``base`` with the fields ``override`` sets."""
    return ObjectParams(
        mass=base.mass if override.mass is None else float(override.mass),
        com=base.com if override.com is None else np.asarray(override.com, float),
        size=base.size if override.size is None else np.asarray(override.size, float),
        inertia=base.inertia if override.inertia is None else np.asarray(override.inertia, float),
        friction=base.friction if override.friction is None else float(override.friction),
    )


class ManipulatedObject:
    """Base of the object kinds. Subclasses set ``kind`` and may set ``model_schema`` / ``default_model`` (the schema
    and default name of their file in models/) and ``params_schema`` (a Section dataclass for ``object.params``; its
    fields named as model fields replace them: ``params_from_model``). They declare what of the scenario's object
    they use: ``actual_fields`` / ``expected_fields`` (of mass, com, size, inertia, friction) and ``motion_fields``
    (of waypoints, follow_distance, offset, force_ramp); anything else given is refused, naming it."""

    kind: ClassVar[str] = ""
    model_schema: ClassVar[type | None] = None
    default_model: ClassVar[str] = ""
    params_schema: ClassVar[type | None] = None
    actual_fields: ClassVar[tuple[str, ...]] = ()  # the object.actual parameters it uses (in the plant)
    expected_fields: ClassVar[tuple[str, ...]] = ()  # the object.expected parameters it uses (in the plan)
    motion_fields: ClassVar[tuple[str, ...]] = ()  # the fields of object that say how it moves
    held_hands: ClassVar[tuple[str, ...]] = HANDS  # the hands that hold it
    metric_names: ClassVar[tuple[str, ...]] = ()  # the numbers ``metrics`` may give (what a study may collect)
    rests_on_floor: ClassVar[bool] = False  # its floor_contacts touch the floor regions (built for it)
    # the config field to change when the grasp points are out of reach at the start
    reach_field: ClassVar[str] = "object.offset"

    def __init__(self, scenario: ScenarioConfig):
        self.scenario = scenario
        self.cfg: ObjectConfig = scenario.object
        self._check_used_fields()
        self.model = None
        if self.model_schema is not None:
            self.model = load_model(self.model_schema, self.cfg.model or self.default_model)
        elif self.cfg.model:
            raise ConfigError(f"object.model: a {self.kind} object has no model file, got {self.cfg.model!r}")
        self.params = self._parse_params()
        self._apply_model_params()
        self.actual = with_overrides(self.model_params(), self.cfg.actual)
        self.expected = with_overrides(self.actual, self.cfg.expected)

    def check_physics(self) -> None:
        """The physics of what the kind was given, once it is built (``make_object`` calls it): the grasp stable
        on the held body, and a floor under an object that rests on it. A kind adds its own checks here."""
        self._check_grasp_stability()
        if self.rests_on_floor:
            self._check_supported()

    def _check_used_fields(self) -> None:
        """Every object.actual / object.expected parameter and motion field given is one the kind uses."""
        params = self.params_schema and [f.name for f in dataclasses.fields(self.params_schema)]
        hint = f"; its own numbers are object.params {params}" if params else ""
        for section, used in (("actual", self.actual_fields), ("expected", self.expected_fields)):
            given = getattr(self.cfg, section)
            for name in PARAM_FIELDS:
                if getattr(given, name) is not None and name not in used:
                    raise ConfigError(f"object.{section}.{name}: a {self.kind} does not use it (object.{section} of a "
                                      f"{self.kind} takes {list(used)}){hint}, got {getattr(given, name)!r}")
        default = ObjectConfig()
        for name in MOTION_FIELDS:
            if name not in self.motion_fields and getattr(self.cfg, name) != getattr(default, name):
                raise ConfigError(f"object.{name}: a {self.kind} does not use it (it moves by "
                                  f"{['object.' + n for n in self.motion_fields]}), got {getattr(self.cfg, name)!r}")

    def _parse_params(self):
        given = dict(self.cfg.params)
        if self.params_schema is None:
            if given:
                raise ConfigError(f"object.params: a {self.kind} object takes no params, got {sorted(given)}")
            return None
        section_data(self.params_schema, given, "object.params")  # names and types, by path
        return yaml_load_typed(schema=self.params_schema, data=yaml.safe_dump(given)).validate("object.params")

    def _apply_model_params(self) -> None:
        """The params given that name model fields replace them; the model's own rules then hold for the result."""
        if self.model is None or self.params is None:
            return
        names = {f.name for f in dataclasses.fields(self.model)}
        given = {k: v for k, v in dataclasses.asdict(self.params).items() if k in names and v is not None}
        if given:
            self.model = dataclasses.replace(self.model, **given).validate("object.params")

    def held_inertia(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(mass, CoM (3), rotational inertia about it (3x3)) of the body the hands hold, in the frame of its grasp
        points (the actual parameters)."""
        return self.actual.mass, np.asarray(self.actual.com, float), central_inertia(self.actual)

    def _check_grasp_stability(self) -> None:
        """The grasp couplings on the held body are stable at sim.time_step (``grasp_stability``); the error names
        what the scenario set that makes the body too light or small (else object.grasp)."""
        mass, com, inertia = self.held_inertia()
        points = [p for h, p in self.grasp_points().items() if h in self.held_hands]
        h = self.scenario.sim.time_step
        value, rotation = grasp_stability(mass, com, inertia, points, self.cfg.grasp, h)
        if value <= GRASP_STABILITY_LIMIT:
            return
        blame = [f"object.actual.{n}" for n in ("inertia", "size", "mass", "com")
                 if getattr(self.cfg.actual, n) is not None]
        what = (f"its smallest principal inertia {np.linalg.eigvalsh(inertia)[0]:.3g} kg m^2" if rotation
                else f"its mass {mass:.3g} kg")
        raise ConfigError(
            f"{blame[0] if blame else 'object.grasp'}: the grasp cannot hold this {self.kind} stably: on "
            f"{what}, the grasp couplings (object.grasp, applied explicitly by the plant) give h^2 k/m + 2 h c/m = "
            f"{value:.3g} at sim.time_step h = {h:g} s, at most {GRASP_STABILITY_LIMIT:g} (4 diverges); make the "
            "object heavier or larger, the grasp softer, or sim.time_step smaller")

    def floor_points(self) -> np.ndarray:
        """(K, 2) where its floor contacts touch the floor, in the object frame (objects that rest on the floor)."""
        raise NotImplementedError

    def support_times(self) -> np.ndarray:
        """The times at which its floor contacts must be over a floor region or terrain: the start."""
        return np.zeros(1)

    def _check_supported(self) -> None:
        """Each floor contact has a floor region (or terrain) under it at ``support_times`` (else it would fall
        through the floor); the error names floor.regions and where the object is."""
        times = self.support_times()
        start = self.start_midpoint()
        mid = start if start is not None else np.array([*self.scenario.plan.midpoint[:2],
                                                        np.radians(self.scenario.plan.midpoint[2])])
        pose = self.planned_pose(times, np.repeat(np.asarray(mid, float)[None, :], times.size, axis=0))
        points = self.floor_points()
        ok = supported(pose, points, self.floor_regions(), self.scenario.floor.terrain)
        if ok.all():
            return
        k, j = np.argwhere(~ok)[0]
        px, py = world_points(pose[k:k + 1], points[j:j + 1])
        at = np.array([px[0, 0], py[0, 0]])
        where = [round(float(pose[k, 0]), 3), round(float(pose[k, 1]), 3), round(float(np.degrees(pose[k, 5])), 1)]
        raise ConfigError(
            f"floor.regions: no floor region or terrain under the {self.kind}'s floor contact {j} at "
            f"{at.round(3).tolist()} m when the {self.kind} is at [x, y, yaw_deg] {where} (t = {times[k]:g} s): it "
            f"would fall through the floor; add a region there or move the {self.kind}")

    # ------------------------------------------------------------------ planning (pure numpy)
    def model_params(self) -> ObjectParams:
        """The physical parameters of the model data (before ``object.actual``)."""
        raise NotImplementedError

    def start_midpoint(self) -> np.ndarray | None:
        """The feet midpoint (x, y, yaw) at t = 0, or None: the scenario's ``plan.midpoint``."""
        return None

    def footsteps(self, limits) -> object | None:
        """A FootstepPlan that follows the object, or None: the scenario's ``plan.footsteps``."""
        return None

    def footstep_error_field(self, landing_time: float) -> str:
        """The config field to blame (with why) when the step landing at ``landing_time`` breaks the step limits."""
        return "object: the feet cannot follow it"

    def planned_pose(self, times: np.ndarray, walking_frame: np.ndarray) -> np.ndarray:
        """(N, 6) planned pose of the object frame at ``times``; ``walking_frame`` (N, 3) is the plan's feet-midpoint
        frame (lomanip.objects.planning.walking_frame)."""
        raise NotImplementedError

    def grasp_points(self) -> dict[str, np.ndarray]:
        """Hand -> grasp point (3,) in the object frame, for the hands in ``held_hands``."""
        raise NotImplementedError

    def planned_hand_wrenches(self, times: np.ndarray, pose: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Hand -> (force (N, 3), moment (N, 3)): the planned wrench the object exerts on the robot at that hand (world
        frame), from the expected parameters and the planned pose."""
        raise NotImplementedError

    # ------------------------------------------------------------------ the plant (Drake)
    def add_to_plant(self, plant) -> PlantHandles:
        """Its bodies and geometry, from the actual parameters (before Finalize)."""
        raise NotImplementedError

    def floor_contact(self):
        """The ContactSpec of its floor contacts (for objects that rest on the floor)."""
        raise NotImplementedError

    def floor_regions(self) -> list:
        """The floor regions with the effective friction this object feels (``object.actual.friction``, when set,
        on every one)."""
        return regions_of(self.scenario.floor, self.actual.friction, self.cfg.actual.friction)

    def spatial_inertia(self, params: ObjectParams):
        """The SpatialInertia of ``params`` about the body origin: the given inertia about the CoM, or a solid box."""
        I = central_inertia(params)
        central = RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
        return SpatialInertia.MakeFromCentralInertia(params.mass, np.asarray(params.com, float), central)

    # ------------------------------------------------------------------ results
    def metrics(self, log, inputs: dict | None = None) -> dict:
        """Metrics of this kind beyond lomanip.metrics.object_metrics (``inputs``: what lomanip.runner.metric_inputs
        gives, e.g. the soles' contact points), named in ``metric_names``."""
        return {}


class FollowedObject(ManipulatedObject):
    """An object the robot follows: it moves through ``object.waypoints`` [t, x, y, yaw_deg] (its origin; a clamped
    cubic spline per stretch between rests), the feet start and stay ``object.follow_distance`` behind it, and a
    step the limits forbid names the waypoint the object reaches too fast. ``height``: the object frame's height."""

    reach_field = "object.follow_distance"
    motion_fields = ("waypoints", "follow_distance")
    height: float = 0.0

    def __init__(self, scenario: ScenarioConfig):
        super().__init__(scenario)
        if len(self.cfg.waypoints) < 2:
            raise ConfigError(f"object.waypoints: a {self.kind} needs at least 2 waypoints [t, x, y, yaw_deg], got "
                              f"{self.cfg.waypoints}")
        self.trajectory = WaypointTrajectory(yaw_of_deg(self.cfg.waypoints))

    def start_midpoint(self) -> np.ndarray:
        return follow_midpoint(self.trajectory.pose(self.trajectory.start)[0], self.cfg.follow_distance)

    def support_times(self) -> np.ndarray:
        """The start and its way through the waypoints (every SUPPORT_CHECK_DT and at each waypoint)."""
        t0, t1 = self.trajectory.start, self.trajectory.end
        return np.unique(np.concatenate([[0.0], np.arange(t0, t1, SUPPORT_CHECK_DT), self.trajectory.waypoints[:, 0]]))

    def footsteps(self, limits):
        fs = self.scenario.plan.footsteps
        return follow_footsteps(self.trajectory, self.cfg.follow_distance, fs.start_time, fs.step_duration,
                                fs.double_support_ratio, fs.swing_height, limits, fs.zmp_inward_offset)

    def footstep_error_field(self, landing_time: float) -> str:
        """The waypoint the object reaches too fast, with its peak speed and turn rate on the way there and the
        rates the feet can follow (a step of ``plan.footsteps.limits`` per ``step_duration``)."""
        times = self.trajectory.waypoints[:, 0]
        k = max(int(min(np.searchsorted(times, landing_time - 1e-9), len(times) - 1)), 1)
        v = self.trajectory.velocity(np.linspace(times[k - 1], times[k], 201))
        fs = self.scenario.plan.footsteps
        return (f"object.waypoints[{k}]: the {self.kind} moves too fast for the feet to follow (up to "
                f"{np.max(np.linalg.norm(v[:, :2], axis=1)):.3g} m/s and {np.degrees(np.max(np.abs(v[:, 2]))):.3g} "
                f"deg/s from waypoint {k - 1}; the feet follow at most {fs.limits.max_forward / fs.step_duration:.3g}"
                f" m/s and {fs.limits.max_yaw_deg / fs.step_duration:.3g} deg/s)")

    def planned_pose(self, times, walking_frame):
        return planar_to_pose(self.trajectory.pose(times), self.height)
