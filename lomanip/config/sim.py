"""The ``sim:`` section: the simulated world (discrete MultibodyPlant, contact, loads, fall detection, logging)."""


from dataclasses import dataclass, field
from typing import Optional

from lomanip.config.plan import WrenchProfileConfig
from lomanip.config.schema import Section, choice, num, sections, vector


@dataclass
class BodyLoadConfig(Section):
    """An external wrench on a robot body (world frame, at ``point`` in the body frame), e.g. a push on the pelvis;
    ``body`` "": the floating base."""

    body: str = ""
    point: list[float] = vector([0.0, 0.0, 0.0], -10.0, 10.0, "m")
    profile: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)


@dataclass
class SimConfig(Section):
    """The simulated world: discrete MultibodyPlant, contact, fall detection."""

    time_step: float = num(0.001, 0.0001, 0.05, "s")  # must divide controller.period (ScenarioConfig.check)
    contact: str = choice("point", ("point", "hydroelastic"))  # robot soles: spheres, or compliant boxes
    # PD actuators in the plant need one of Drake's SAP-family approximations
    discrete_contact_approximation: str = choice("sap", ("sap", "similar", "lagged"))
    floor_friction: float = num(1.0, 0.0, 10.0, lo_open=True)
    foot_friction: float = num(1.0, 0.0, 10.0, lo_open=True)
    foot_contact_stiffness: float = num(0.0, 0.0, 1.0e9, "N/m")  # per sole sphere (point contact); 0: Drake's default
    foot_contact_dissipation: float = num(0.0, 0.0, 1.0e4, "s/m")  # Hunt-Crossley; 0: Drake's default
    fall_tilt_deg: float = num(30.0, 0.0, 90.0, "deg", lo_open=True)
    # the floating base below this height is a fall; null: the robot model's (standing.fall_height)
    fall_height: Optional[float] = num(None, 0.0, 3.0, "m", lo_open=True, optional=True)
    touchdown_window: float = num(0.1, 0.0, 10.0, "s")  # a swing foot this close to its planned touchdown ...
    touchdown_force: float = num(30.0, 0.0, 1.0e4, "N")  # ... and loaded this much has landed
    loads: list[BodyLoadConfig] = sections(max_items=100)
    log: str = choice("standard", ("standard", "full"))  # 'full' adds the stabilizer's and the IK's internals
