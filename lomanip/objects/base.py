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
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from lomanip.config.loading import load_model
from lomanip.config.objects import ObjectConfig, ObjectParamsConfig
from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError, section_data
from lomanip.layouts import HANDS
from lomanip.objects.floor import regions_of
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
    and default name of their file in models/) and ``params_schema`` (a Section dataclass for ``object.params``)."""

    kind: ClassVar[str] = ""
    model_schema: ClassVar[type | None] = None
    default_model: ClassVar[str] = ""
    params_schema: ClassVar[type | None] = None
    held_hands: ClassVar[tuple[str, ...]] = HANDS  # the hands that hold it
    rests_on_floor: ClassVar[bool] = False  # its floor_contacts touch the floor regions (built for it)
    # the config field to change when the grasp points are out of reach at the start
    reach_field: ClassVar[str] = "object.offset"

    def __init__(self, scenario: ScenarioConfig):
        self.scenario = scenario
        self.cfg: ObjectConfig = scenario.object
        self.model = None
        if self.model_schema is not None:
            self.model = load_model(self.model_schema, self.cfg.model or self.default_model)
        elif self.cfg.model:
            raise ConfigError(f"object.model: a {self.kind} object has no model file, got {self.cfg.model!r}")
        self.params = self._parse_params()
        self.actual = with_overrides(self.model_params(), self.cfg.actual)
        self.expected = with_overrides(self.actual, self.cfg.expected)

    def _parse_params(self):
        given = dict(self.cfg.params)
        if self.params_schema is None:
            if given:
                raise ConfigError(f"object.params: a {self.kind} object takes no params, got {sorted(given)}")
            return None
        section_data(self.params_schema, given, "object.params")  # names and types, by path
        return yaml_load_typed(schema=self.params_schema, data=yaml.safe_dump(given)).validate("object.params")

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
        if params.inertia is None:
            x, y, z = params.size
            m = params.mass
            central = RotationalInertia(m / 12 * (y * y + z * z), m / 12 * (x * x + z * z), m / 12 * (x * x + y * y))
        else:
            central = RotationalInertia(*params.inertia)
        return SpatialInertia.MakeFromCentralInertia(params.mass, np.asarray(params.com, float), central)

    # ------------------------------------------------------------------ results
    def metrics(self, log, inputs: dict | None = None) -> dict:
        """Metrics of this kind beyond lomanip.metrics.object_metrics (``inputs``: what lomanip.runner.metric_inputs
        gives, e.g. the soles' contact points)."""
        return {}


class FollowedObject(ManipulatedObject):
    """An object the robot follows: it moves through ``object.waypoints`` [t, x, y, yaw_deg] (its origin; a clamped
    cubic spline per stretch between rests), the feet start and stay ``object.follow_distance`` behind it, and a
    step the limits forbid names the waypoint the object reaches too fast. ``height``: the object frame's height."""

    reach_field = "object.follow_distance"
    height: float = 0.0

    def __init__(self, scenario: ScenarioConfig):
        super().__init__(scenario)
        if len(self.cfg.waypoints) < 2:
            raise ConfigError(f"object.waypoints: a {self.kind} needs at least 2 waypoints [t, x, y, yaw_deg], got "
                              f"{self.cfg.waypoints}")
        self.trajectory = WaypointTrajectory(yaw_of_deg(self.cfg.waypoints))

    def start_midpoint(self) -> np.ndarray:
        return follow_midpoint(self.trajectory.pose(self.trajectory.start)[0], self.cfg.follow_distance)

    def footsteps(self, limits):
        fs = self.scenario.plan.footsteps
        return follow_footsteps(self.trajectory, self.cfg.follow_distance, fs.start_time, fs.step_duration,
                                fs.double_support_ratio, fs.swing_height, limits, fs.zmp_inward_offset)

    def footstep_error_field(self, landing_time: float) -> str:
        times = self.trajectory.waypoints[:, 0]
        k = int(min(np.searchsorted(times, landing_time - 1e-9), len(times) - 1))
        return f"object.waypoints[{max(k, 1)}]: the {self.kind} moves too fast for the feet to follow"

    def planned_pose(self, times, walking_frame):
        return planar_to_pose(self.trajectory.pose(times), self.height)
