"""The DcmStabilizer closing the loop around a reduced robot (LipmZmpLagPlant): the ST's own model of the robot,
for tests of section V without the humanoid."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from lomanip.diagram.blocks import Blocks, add_logging, collect_log
from lomanip.dynamics import omega as lipm_omega
from lomanip.logs import Log
from lomanip.systems.logger import TickLogger
from lomanip.systems.reduced_models import HandWrenchSource, LipmZmpLagPlant
from lomanip.systems.stabilizer import DcmStabilizer


@dataclass
class ReducedLoop:
    """The DcmStabilizer closing the loop around a reduced robot (LipmZmpLagPlant)."""

    diagram: Diagram
    plant: object
    stabilizer: object
    logger: TickLogger

    def simulate(self, duration: float) -> Log:
        sim = Simulator(self.diagram)
        sim.Initialize()
        sim.AdvanceTo(duration)
        return collect_log(self.logger, {"kind": "reduced"})


def build_reduced_loop(
    st,
    dt: float,
    mass: float,
    com_height: float,
    rho_plant: float,
    hand_wrenches_fn,
    kappa_desired: float = 1.0,
    gamma_desired=(0.0, 0.0),
    com_desired=(0.0, 0.0),
    zmp_desired=(0.0, 0.0),
    com0=(0.0, 0.0),
    com_vel0=(0.0, 0.0),
    plant_dt: float | None = None,
) -> ReducedLoop:
    """PG stand-in (constant desired signals) -> DcmStabilizer -> LipmZmpLagPlant -> back, with hand wrenches from
    ``hand_wrenches_fn(t)`` acting on the plant and measured by the ST (whose ZMP lag model is ``st.zmp_lag_rho``;
    the plant's is ``rho_plant``). Logs plant and ST signals every ``dt``."""
    w = lipm_omega(com_height)
    b = DiagramBuilder()
    blocks = Blocks(b)
    plant = blocks.add("plant", LipmZmpLagPlant(mass, com_height, rho_plant, plant_dt or dt, com0, com_vel0,
                                                zmp0=zmp_desired), {"zmp_command": "st.zmp_command",
                                                                    "hand_wrenches": "hands.hand_wrenches"})
    blocks.add("hands", HandWrenchSource(hand_wrenches_fn))
    desired = {
        "com_desired": [*com_desired, com_height],
        "com_vel_desired": [0.0, 0.0, 0.0],
        "com_acc_desired": [0.0, 0.0, 0.0],
        "zmp_desired": list(zmp_desired),
        "kappa_desired": [kappa_desired],
        "gamma_desired": list(gamma_desired),
        "zmp_command_offset": [0.0, 0.0],
    }
    for name, value in desired.items():
        blocks.add(f"pg_{name}", ConstantVectorSource(value))
    st_sys = blocks.add("st", DcmStabilizer(st, dt, mass, w, st.zmp_lag_rho), {
        **{name: f"pg_{name}.y0" for name in desired}, "com": "plant.com", "com_vel": "plant.com_vel",
        "zmp": "plant.zmp", "hand_wrenches": "hands.hand_wrenches"})
    blocks.connect()
    channels = {
        "plant": ("com", "com_vel", "zmp", "dcm"),
        "st": ("zmp_command", "dcm_error", "com_target", "dcm_target", "gamma_error", "gamma_error_low",
               "gamma_error_high", "gamma_error_high_rate", "net_wrench", "com_acc_command"),
    }
    logger = add_logging(blocks, dt, extra=channels)
    return ReducedLoop(b.Build(), plant, st_sys, logger)
