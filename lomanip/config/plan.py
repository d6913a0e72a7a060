"""The ``plan:`` section of a scenario: feet midpoint, footsteps, and the hands' tasks and wrench profiles."""


from dataclasses import dataclass, field
from typing import Optional

from lomanip.config.schema import Section, choice, integer, num, require, rows, sections, vector
from lomanip.layouts import FEET

T_MAX = 3600.0  # s: the latest time any schedule may name (runs are shorter: ScenarioConfig.duration)
F_MAX = 1.0e4  # N: the largest force component of a wrench profile
N_MAX = 1.0e3  # N m: the largest moment component
X_MAX = 1.0e3  # m: the largest world coordinate
SWING_PROFILES = ("cubic", "quintic")  # lomanip.footsteps implements each
FOOTSTEP_KINDS = ("none", "in_place", "walk", "list")


# ---------------------------------------------------------------------------------------------------- hand wrenches
@dataclass
class WrenchLevelConfig(Section):
    """Ramp (cubic, over ``ramp`` seconds from ``time``) to a new constant wrench acting on the robot (world frame)."""

    time: float = num(0.0, 0.0, T_MAX, "s")
    ramp: float = num(1.0, 0.0, 600.0, "s")
    force: list[float] = vector([0.0, 0.0, 0.0], -F_MAX, F_MAX, "N")
    moment: list[float] = vector([0.0, 0.0, 0.0], -N_MAX, N_MAX, "N m")


@dataclass
class WrenchSinusoidConfig(Section):
    """amplitude * sin(2 pi (t - start) / period + phase) for ``cycles`` periods from ``start``."""

    start: float = num(0.0, 0.0, T_MAX, "s")
    period: float = num(1.0, 0.001, 600.0, "s")
    cycles: float = num(1.0, 0.0, 1.0e5)
    force: list[float] = vector([0.0, 0.0, 0.0], -F_MAX, F_MAX, "N")
    moment: list[float] = vector([0.0, 0.0, 0.0], -N_MAX, N_MAX, "N m")
    phase_deg: float = num(0.0, -360.0, 360.0, "deg")


@dataclass
class WrenchProfileConfig(Section):
    """Levels one after another (each starts when the previous ramp has ended), plus sinusoids on top."""

    levels: list[WrenchLevelConfig] = sections(max_items=1000)
    sinusoids: list[WrenchSinusoidConfig] = sections(max_items=100)

    def check(self, path: str) -> None:
        prev = 0.0
        for i, lv in enumerate(self.levels):
            require(lv.time >= prev - 1e-12, f"{path}.levels[{i}].time",
                    f"must be >= the previous level's end {prev:g} s", lv.time)
            prev = lv.time + lv.ramp


HAND_FRAMES = ("world", "midpoint", "object")


@dataclass
class HandConfig(Section):
    """A hand task: the hand holds ``position`` / ``rpy_deg`` in ``frame`` ('world'; 'midpoint': the plan's feet
    midpoint frame, which walks with the robot; 'object': the object's planned pose). ``reference`` is a planned wrench
    on the robot (world frame; the PG and the ST's gamma^d know it) applied at the hand in simulation; ``disturbance``
    is applied on top of it and is unknown to the controller. A hand that holds the object takes its pose and planned
    wrench from the object, and adds these profiles."""

    contact: bool = True
    frame: str = choice("world", HAND_FRAMES)
    # position in ``frame``; None: where the gripper is in the nominal posture (in that frame at the start)
    position: Optional[list[float]] = vector(None, -X_MAX, X_MAX, "m", n=3, optional=True)
    rpy_deg: Optional[list[float]] = vector(None, -360.0, 360.0, "deg", n=3, optional=True)
    reference: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)
    disturbance: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)


# ---------------------------------------------------------------------------------------------------- footsteps
@dataclass
class StepLimitsConfig(Section):
    """A step's landing pose in the support foot's frame: beside it at ``nominal_width``, within ``max_forward``,
    ``max_lateral`` outwards and ``max_yaw_deg``; inwards the feet centres stay ``min_width`` apart."""

    max_forward: float = num(0.15, 0.0, 1.0, "m", lo_open=True)
    max_lateral: float = num(0.10, 0.0, 1.0, "m", lo_open=True)
    max_yaw_deg: float = num(12.5, 0.0, 90.0, "deg", lo_open=True)
    # null: the robot model's (standing.feet_width, standing.min_feet_width)
    nominal_width: Optional[float] = num(None, 0.0, 1.0, "m", lo_open=True, optional=True)
    min_width: Optional[float] = num(None, 0.0, 1.0, "m", lo_open=True, optional=True)

    def check(self, path: str) -> None:
        if self.min_width is None or self.nominal_width is None:
            return
        require(self.min_width <= self.nominal_width, f"{path}.min_width",
                f"must be <= nominal_width = {self.nominal_width:g} m", self.min_width)


@dataclass
class FootstepEntryConfig(Section):
    """One step of an explicit list: ``foot`` lands with its sole centre at (x, y) and yaw ``yaw_deg``."""

    foot: str = choice("left", FEET)
    x: float = num(0.0, -X_MAX, X_MAX, "m")
    y: float = num(0.0, -X_MAX, X_MAX, "m")
    yaw_deg: float = num(0.0, -720.0, 720.0, "deg")


@dataclass
class FootstepsConfig(Section):
    """kind: 'none' (stand), 'in_place' (``num_steps`` steps on the spot), 'walk' (``segments`` of relative midpoint
    motion [dx, dy, dyaw_deg]), 'list' (explicit ``steps``, back to back)."""

    kind: str = choice("none", FOOTSTEP_KINDS)
    start_time: float = num(1.0, 0.0, T_MAX, "s")
    step_duration: float = num(0.8, 0.1, 10.0, "s")
    double_support_ratio: float = num(0.125, 0.0, 1.0, lo_open=True, hi_open=True)
    swing_height: float = num(0.05, 0.0, 0.3, "m")
    # fractions of the swing over which the foot moves horizontally, and the profile ('cubic', or 'quintic': minimum
    # jerk); BaselineWalkingController's is [0.25, 0.75], cubic
    swing_window: list[float] = vector([0.0, 1.0], 0.0, 1.0)
    swing_profile: str = choice("cubic", SWING_PROFILES)
    num_steps: int = integer(0, 0, 10_000)
    first_foot: str = choice("left", FEET)
    segments: list[list[float]] = rows([], 3, (-100.0, -100.0, -360.0), (100.0, 100.0, 360.0), ("m", "m", "deg"),
                                       max_rows=1000)
    steps: list[FootstepEntryConfig] = sections(max_items=10_000)
    zmp_inward_offset: Optional[float] = num(None, 0.0, 0.1, "m", optional=True)  # null: the robot model's
    limits: StepLimitsConfig = field(default_factory=StepLimitsConfig)

    def check(self, path: str) -> None:
        a, b = self.swing_window
        require(a < b, f"{path}.swing_window", "must be [start, end] with 0 <= start < end <= 1", self.swing_window)


@dataclass
class PlanConfig(Section):
    """``hand_force_scale`` multiplies every hand wrench profile (reference and disturbance): the test cases use forces
    scaled to the default robot's weight (the paper's x 0.6); 1/0.6 gives the paper's magnitudes. ``com_height`` null: the robot model's
    (standing.com_height, the nominal posture's)."""

    com_height: Optional[float] = num(None, 0.1, 3.0, "m", optional=True)
    hand_force_scale: float = num(1.0, 0.0, 100.0)
    # initial feet midpoint x, y, yaw_deg
    midpoint: list[float] = vector([0.0, 0.0, 0.0], (-X_MAX, -X_MAX, -360.0), (X_MAX, X_MAX, 360.0),
                                   ("m", "m", "deg"))
    footsteps: FootstepsConfig = field(default_factory=FootstepsConfig)
    left_hand: HandConfig = field(default_factory=lambda: HandConfig(contact=False))
    right_hand: HandConfig = field(default_factory=lambda: HandConfig(contact=False))
