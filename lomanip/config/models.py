"""Model data: the scenario's ``robot:`` section and the schema of the robot overlay ``models/<robot>.yaml``.
(Each object kind declares the schema of its own model file: lomanip.objects.)"""


from dataclasses import dataclass

import numpy as np

from lomanip.config.controller import DT_MAX, DT_MIN
from lomanip.config.paths import MODELS_DIR
from lomanip.config.schema import Section, join, mapping, model_name, num, require, rows, sections, vector


@dataclass
class RobotConfig(Section):
    """Robot parameters the controller needs. ``mass`` 0 means: from the model."""

    model: str = model_name("jvrc1", lambda: MODELS_DIR)  # models/<model>.yaml
    mass: float = num(0.0, 0.0, 1000.0, "kg")
    # CoP region of each sole, about the sole frame (mc_rtc's JVRC-1 values)
    sole_half_length: float = num(0.10, 0.0, 0.5, "m", lo_open=True)
    sole_half_width: float = num(0.04, 0.0, 0.5, "m", lo_open=True)

    def check(self, path: str) -> None:
        require(self.mass == 0.0 or self.mass >= 1.0, f"{path}.mass", "must be 0 (from the model) or in [1, 1000] kg",
                self.mass)


@dataclass
class FootModel(Section):
    body: str = ""
    sole_offset: list[float] = vector([0.0, 0.0, 0.0], -1.0, 1.0, "m")


@dataclass
class HandModel(Section):
    body: str = ""
    gripper_offset: list[float] = vector([0.0, 0.0, 0.0], -1.0, 1.0, "m")
    gripper_rpy_deg: list[float] = vector([0.0, 0.0, 0.0], -360.0, 360.0, "deg")


@dataclass
class ZmpLagPoint(Section):
    """The ZMP lag rho of (15) identified at one controller period (scripts/identify_zmp_lag.py)."""

    period: float = num(0.002, DT_MIN, DT_MAX, "s")
    rho: float = num(400.0, 1.0, 1.0e4, "rad/s")


@dataclass
class RobotModel(Section):
    """models/jvrc1.yaml: what we add to the robot's URDF (sole frames and contact points, sensor and gripper frames,
    PD gains, effort limits, the nominal posture)."""

    description: str = ""
    weld_fingers: bool = True
    floating_base: str = "PELVIS_S"
    torso: str = "WAIST_R_S"
    feet: dict[str, FootModel] = sections(dict, max_items=2)
    sole_contact_points: list[list[float]] = rows([], 2, -1.0, 1.0, "m", min_rows=3, max_rows=100)  # x, y in the sole
    sole_sphere_radius: float = num(0.01, 0.0, 0.1, "m", lo_open=True)
    sole_box_size: list[float] = vector([0.252, 0.1, 0.02], 0.0, 1.0, "m", lo_open=True)
    hands: dict[str, HandModel] = sections(dict, max_items=2)
    pd_gains: dict[str, list[float]] = mapping(vector([0.0, 0.0], 0.0, 1.0e6))  # joint-name pattern: [kp, kd]
    # actuator effort limits [N m]: each joint's URDF <limit effort>, unless named here ("default": all the others)
    effort_limits: dict[str, float] = mapping(num(0.0, 0.0, 1.0e4, "N m", lo_open=True))
    nominal_posture_deg: dict[str, float] = mapping(num(0.0, -360.0, 360.0, "deg"))
    # rho of (15) per controller period, increasing periods; ``st.zmp_lag_rho: 0`` takes it from here at pg.dt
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
        for key in ("feet", "hands"):
            require(set(getattr(self, key)) == {"left", "right"}, join(path, key), "must name 'left' and 'right'",
                    sorted(getattr(self, key)))
