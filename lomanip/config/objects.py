"""The ``cart:`` section of a scenario: the pushed cart's trajectory, expected friction, floor regions and grasp."""


from dataclasses import dataclass, field

from lomanip.config.paths import MODELS_DIR
from lomanip.config.plan import T_MAX, X_MAX
from lomanip.config.schema import Section, model_name, num, require, rows, sections, vector

FRICTION_MAX = 2.0  # an effective cart-floor coefficient above 2 is no floor


@dataclass
class FloorRegionConfig(Section):
    """A rectangle of floor (centre xy, size xy) under the cart with the *effective* cart-floor friction
    coefficient (what the cart feels; the region's own coefficient is derived with Drake's combination rule)."""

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
class GraspConfig(Section):
    """The compliant coupling (LinearBushingRollPitchYaw) of each gripper to the handle."""

    force_stiffness: float = num(3000.0, 0.0, 1.0e6, "N/m")  # stiffer turns mm of step bobbing into tens of N
    force_damping: float = num(100.0, 0.0, 1.0e5, "N s/m")
    torque_stiffness: float = num(50.0, 0.0, 1.0e5, "N m/rad")
    torque_damping: float = num(1.0, 0.0, 1.0e4, "N m s/rad")


@dataclass
class CartConfig(Section):
    """Cart pushing: the cart (models/<model>.yaml) follows ``waypoints`` [t, x, y, yaw_deg] of its origin (a clamped
    cubic spline through the waypoints, at rest at both ends); the feet follow ``follow_distance`` behind it; the
    planned hand wrenches come from ``expected_friction`` mu m g along the motion, split over the hands, ramped over
    ``force_ramp`` seconds."""

    enabled: bool = False
    model: str = model_name("cart", lambda: MODELS_DIR)
    waypoints: list[list[float]] = rows([], 4, (0.0, -X_MAX, -X_MAX, -720.0), (T_MAX, X_MAX, X_MAX, 720.0),
                                        ("s", "m", "m", "deg"), max_rows=1000)
    follow_distance: float = num(0.65, 0.0, 5.0, "m", lo_open=True)
    expected_friction: float = num(0.1, 0.0, FRICTION_MAX)
    force_ramp: float = num(1.0, 0.0, 600.0, "s")
    regions: list[FloorRegionConfig] = sections(max_items=100)
    friction_changes: list[FrictionChangeConfig] = sections(max_items=1000)
    grasp: GraspConfig = field(default_factory=GraspConfig)

    def check(self, path: str) -> None:
        names: set[str] = set()
        for i, r in enumerate(self.regions):
            require(bool(r.name) and r.name not in names, f"{path}.regions[{i}].name", "must be a unique non-empty name",
                    r.name)
            names.add(r.name)
        for i, ch in enumerate(self.friction_changes):
            require(ch.region in names, f"{path}.friction_changes[{i}].region", f"must name a region of {sorted(names)}",
                    ch.region)
        if not self.enabled:
            return
        require(len(self.waypoints) >= 2, f"{path}.waypoints", "needs at least 2 waypoints [t, x, y, yaw_deg]",
                self.waypoints)
        for i in range(1, len(self.waypoints)):
            require(self.waypoints[i][0] > self.waypoints[i - 1][0], f"{path}.waypoints[{i}][0]",
                    f"times must increase (the previous waypoint is at {self.waypoints[i - 1][0]:g} s)",
                    self.waypoints[i][0])
