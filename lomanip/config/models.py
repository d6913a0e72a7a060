"""Model data: the scenario's ``robot:`` section and the schema of the robot overlay ``models/<robot>.yaml``.
(Each object kind declares the schema of its own model file: lomanip.objects.)"""


from dataclasses import dataclass, field
from pathlib import PurePosixPath
from typing import Optional

import numpy as np

from lomanip.config.controller import DT_MAX, DT_MIN
from lomanip.config.schema import Section, join, mapping, model_name, num, require, rows, sections, vector
from lomanip.layouts import FEET, HANDS


@dataclass
class RobotConfig(Section):
    """Which robot (``name``: models/<name>.yaml) and what the controller assumes of it. ``mass`` 0 and a null CoP
    region mean: the robot model's."""

    name: str = model_name("", optional=True)  # models/<name>.yaml; "": the default robot
    mass: float = num(0.0, 0.0, 1000.0, "kg")
    # CoP region of each sole, about the sole frame; null: the robot model's
    sole_half_length: Optional[float] = num(None, 0.0, 0.5, "m", lo_open=True, optional=True)
    sole_half_width: Optional[float] = num(None, 0.0, 0.5, "m", lo_open=True, optional=True)

    def check(self, path: str) -> None:
        require(self.mass == 0.0 or self.mass >= 1.0, f"{path}.mass", "must be 0 (from the model) or in [1, 1000] kg",
                self.mass)


@dataclass
class SensorLinkModel(Section):
    """``body`` is the sensor link: the massless child of a weld whose reaction is the F/T reading. With ``parent``
    set, the loader adds that link, welded to the URDF link ``parent`` at ``xyz`` / ``rpy_deg`` (a robot without F/T
    sensors there); otherwise the URDF has it."""

    body: str = ""
    parent: str = ""
    xyz: list[float] = vector([0.0, 0.0, 0.0], -1.0, 1.0, "m")
    rpy_deg: list[float] = vector([0.0, 0.0, 0.0], -360.0, 360.0, "deg")


@dataclass
class FootModel(SensorLinkModel):
    """A foot: its sensor link (at the ankle) and the sole frame on it."""

    sole_offset: list[float] = vector([0.0, 0.0, 0.0], -1.0, 1.0, "m")


@dataclass
class HandModel(SensorLinkModel):
    """A hand: its sensor link and the gripper frame on it (where hand loads act and hand tasks are given)."""

    gripper_offset: list[float] = vector([0.0, 0.0, 0.0], -1.0, 1.0, "m")
    gripper_rpy_deg: list[float] = vector([0.0, 0.0, 0.0], -360.0, 360.0, "deg")


@dataclass
class UrdfSource(Section):
    """Where the robot's URDF comes from: either a file of an installed Python distribution (never copied into this
    repository), ``path`` relative to the distribution's root and one of its files, with ``extra`` the lomanip install
    extra that brings it (``pip install 'lomanip[EXTRA]'``, "" when lomanip's own dependencies do); or ``file``, a
    URDF in the model file's own folder (or below it), relative to that folder. Neither climbs out (no ``..``, not
    absolute)."""

    distribution: str = ""
    path: str = ""
    extra: str = ""
    file: str = ""

    def check(self, path: str) -> None:
        if self.file:
            require(not self.distribution and not self.path, path, "must give either file or the distribution and "
                    "the path, not both", [self.file, self.distribution, self.path])
        else:
            require(bool(self.distribution) and bool(self.path), path, "must give the distribution and the path (or "
                    "file, beside the model file)", [self.distribution, self.path])
        for name in ("path", "file"):
            value = getattr(self, name)
            require(not value or inside(value), join(path, name), "must be a relative path that stays inside "
                    + ("the distribution" if name == "path" else "the model file's folder") + " (no '..')", value)


def inside(relative: str) -> bool:
    """Whether the path ``relative`` stays inside the folder it is relative to: not absolute, no ``..``, no ``~``."""
    p = PurePosixPath(relative.replace("\\", "/"))
    return not p.is_absolute() and ".." not in p.parts and not relative.startswith("~")


@dataclass
class StandingModel(Section):
    """How the robot stands and steps: the CoM height of the nominal posture (the LIPM's), the feet centres' distance,
    the closest the feet may come, the CoP region of each sole about its frame, the planned ZMP's inward offset in
    single support, and the base height below which it has fallen. Each must be given (0: not set)."""

    com_height: float = num(0.0, 0.0, 3.0, "m")
    feet_width: float = num(0.0, 0.0, 1.0, "m")
    min_feet_width: float = num(0.0, 0.0, 1.0, "m")
    sole_half_length: float = num(0.0, 0.0, 0.5, "m")
    sole_half_width: float = num(0.0, 0.0, 0.5, "m")
    zmp_inward_offset: float = num(0.02, 0.0, 0.1, "m")  # the single-support ZMP's offset towards the other foot
    fall_height: float = num(0.0, 0.0, 3.0, "m")

    def check(self, path: str) -> None:
        for name in ("com_height", "feet_width", "min_feet_width", "sole_half_length", "sole_half_width",
                     "fall_height"):
            require(getattr(self, name) > 0.0, join(path, name), "must be set (> 0): the robot's own", 0.0)
        require(self.com_height >= 0.1, join(path, "com_height"), "must be >= 0.1 m", self.com_height)
        require(self.min_feet_width <= self.feet_width, join(path, "min_feet_width"),
                f"must be <= feet_width = {self.feet_width:g} m", self.min_feet_width)
        require(self.zmp_inward_offset < self.sole_half_width, join(path, "zmp_inward_offset"),
                f"must be < sole_half_width = {self.sole_half_width:g} m", self.zmp_inward_offset)


@dataclass
class ZmpLagPoint(Section):
    """The ZMP lag rho of (15) identified at one controller period (scripts/identify_zmp_lag.py)."""

    period: float = num(0.002, DT_MIN, DT_MAX, "s")
    rho: float = num(400.0, 1.0, 1.0e4, "rad/s")


@dataclass
class RobotModel(Section):
    """models/<robot>.yaml: everything robot-specific. The URDF's source and how it is edited for Drake (every visual
    and collision geometry is dropped: the soles get ours), the floating base and the torso links, the sensor links
    and the sole and gripper frames on them, sole contact points, PD gains, effort limits, how it stands, the nominal
    posture's seed (the joints in ``solve_joints`` are then solved by the whole-body IK for the feet flat and the CoM
    over their midpoint) and the ZMP lag of (15) per controller period."""

    description: str = ""
    urdf: UrdfSource = field(default_factory=UrdfSource)
    drop_links: list[str] = sections(max_items=100)  # URDF links removed (with the joints to them)
    weld_joints: list[str] = sections(max_items=100)  # substrings: every joint whose name has one becomes fixed
    floating_base: str = ""
    torso: str = ""
    feet: dict[str, FootModel] = sections(dict, max_items=2)
    sole_contact_points: list[list[float]] = rows([], 2, -1.0, 1.0, "m", min_rows=3, max_rows=100)  # x, y in the sole
    sole_sphere_radius: float = num(0.01, 0.0, 0.1, "m", lo_open=True)
    sole_box_size: list[float] = vector([0.252, 0.1, 0.02], 0.0, 1.0, "m", lo_open=True)
    hands: dict[str, HandModel] = sections(dict, max_items=2)
    pd_gains: dict[str, list[float]] = mapping(vector([0.0, 0.0], 0.0, 1.0e6))  # joint-name pattern: [kp, kd]
    # actuator effort limits [N m]: each joint's URDF <limit effort>, unless named here ("default": all the others)
    effort_limits: dict[str, float] = mapping(num(0.0, 0.0, 1.0e4, "N m", lo_open=True))
    standing: StandingModel = field(default_factory=StandingModel)
    # the nominal posture: these joint angles (0 for the others), then the joints whose names contain one of
    # ``solve_joints`` (with the floating base) solved by the IK
    nominal_posture_deg: dict[str, float] = mapping(num(0.0, -360.0, 360.0, "deg"))
    solve_joints: list[str] = sections(max_items=100)
    # rho of (15) per controller period, increasing periods; ``st.zmp_lag_rho: 0`` takes it from here at
    # controller.period
    zmp_lag: list[ZmpLagPoint] = sections(max_items=50)

    def zmp_lag_rho(self, period: float) -> float:
        """rho at the controller period ``period``: linear between the identified periods, the nearest one outside
        them."""
        if not self.zmp_lag:
            raise ValueError("the robot model has no zmp_lag table: set st.zmp_lag_rho")
        return float(np.interp(period, [p.period for p in self.zmp_lag], [p.rho for p in self.zmp_lag]))

    def check(self, path: str) -> None:
        periods = [p.period for p in self.zmp_lag]
        require(all(a < b for a, b in zip(periods, periods[1:])), join(path, "zmp_lag"),
                "must list increasing periods", periods)
        require(bool(self.floating_base), join(path, "floating_base"), "must name the URDF's root link")
        require(bool(self.torso), join(path, "torso"), "must name the link whose orientation the IK holds upright")
        require(bool(self.solve_joints), join(path, "solve_joints"),
                "must name (parts of) the joints the IK solves for the nominal posture: the legs'")
        for key, limbs in (("feet", FEET), ("hands", HANDS)):
            require(set(getattr(self, key)) == set(limbs), join(path, key), f"must name {' and '.join(map(repr, limbs))}",
                    sorted(getattr(self, key)))
