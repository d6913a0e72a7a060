"""The one place that wires blocks into Drake Diagrams.

``build_planner`` wires the ReferenceGenerator and the PreviewControlPG (the pattern-generation half of Fig. 1) with
loggers at the controller period; ``simulate_planner`` runs it and returns a ``Log``.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from lomanip import config as cfgmod
from lomanip.logs import Log, versions
from lomanip.plan import ReferencePlan
from lomanip.preview import preview_gains
from lomanip.robot import model_mass
from lomanip.systems.pattern_generator import PreviewControlPG, planned_scale_offset
from lomanip.systems.reference import ReferenceGenerator


def scenario_mass(cfg: cfgmod.ScenarioConfig) -> float:
    return cfg.robot.mass if cfg.robot.mass > 0.0 else model_mass()


def make_pg(builder: DiagramBuilder, cfg: cfgmod.ScenarioConfig, plan: ReferencePlan) -> PreviewControlPG:
    """Add the PG fed by the plan's horizon; its initial CoM is on the ext-ZMP it plans for at t = 0."""
    gains = preview_gains(cfg.pg.dt, plan.omega, cfg.pg.horizon, cfg.pg.Q, cfg.pg.R)
    kappa0, gamma0 = planned_scale_offset(plan.kappa[:1], plan.gamma[:1], cfg.pg.kappa, cfg.pg.hand_wrenches)
    c0 = kappa0[0] * plan.zmp[0] - gamma0[0]
    pg = builder.AddNamedSystem("pg", PreviewControlPG(gains, plan.com_height, c0, cfg.pg.kappa, cfg.pg.hand_wrenches))
    return pg


def connect_reference_to_pg(builder: DiagramBuilder, ref: ReferenceGenerator, pg: PreviewControlPG) -> None:
    for name in ("zmp_ref_horizon", "kappa_horizon", "gamma_horizon"):
        builder.Connect(ref.GetOutputPort(name), pg.GetInputPort(name))


@dataclass
class Planner:
    diagram: Diagram
    plan: ReferencePlan
    loggers: dict[str, VectorLogSink]


PLANNER_CHANNELS = {
    "ref": (
        "zmp_ref",
        "ext_zmp_ref",
        "kappa",
        "gamma",
        "contact_phase",
        "left_foot_pose",
        "right_foot_pose",
        "left_hand_wrench",
        "right_hand_wrench",
    ),
    "pg": ("com", "com_vel", "com_acc", "dcm", "zmp", "ext_zmp", "kappa", "gamma"),
}


def build_planner(cfg: cfgmod.ScenarioConfig) -> Planner:
    """ReferenceGenerator -> PreviewControlPG, with every output in PLANNER_CHANNELS logged at the PG period."""
    plan = ReferencePlan.from_config(cfg, scenario_mass(cfg))
    builder = DiagramBuilder()
    ref = builder.AddNamedSystem("reference", ReferenceGenerator(plan))
    pg = make_pg(builder, cfg, plan)
    connect_reference_to_pg(builder, ref, pg)
    loggers = {}
    for sys_name, ports in PLANNER_CHANNELS.items():
        system = ref if sys_name == "ref" else pg
        for port in ports:
            loggers[f"{sys_name}.{port}"] = LogVectorOutput(system.GetOutputPort(port), builder, publish_period=cfg.pg.dt)
    return Planner(builder.Build(), plan, loggers)


def collect_log(diagram: Diagram, context, loggers: dict[str, VectorLogSink], meta: dict) -> Log:
    """Channels of every logger, trimmed to a common length."""
    data = {}
    time = None
    for name, lg in loggers.items():
        log = lg.FindLog(context)
        if time is None or log.sample_times().size < time.size:
            time = log.sample_times().copy()
        data[name] = log.data().T.copy()
    n = time.size
    return Log(time=time, channels={k: v[:n] for k, v in data.items()}, meta=meta)


def run_meta(cfg: cfgmod.ScenarioConfig, kind: str) -> dict:
    """What a log records besides its channels: the resolved config, versions, the sole CoP region."""
    return {
        "kind": kind,
        "description": cfg.description,
        "config": cfgmod.dump_scenario(cfg),
        "versions": versions(),
        "sole": {"half_length": cfg.robot.sole_half_length, "half_width": cfg.robot.sole_half_width},
    }


def simulate_planner(cfg: cfgmod.ScenarioConfig, duration: float | None = None) -> Log:
    """Run the planning diagram for ``duration`` (default: the scenario's) and return its log."""
    planner = build_planner(cfg)
    sim = Simulator(planner.diagram)
    sim.Initialize()
    sim.AdvanceTo(cfg.duration if duration is None else duration)
    meta = run_meta(cfg, "planner")
    return collect_log(planner.diagram, sim.get_context(), planner.loggers, meta)


@dataclass
class ReducedLoop:
    """The DcmStabilizer closing the loop around a reduced robot (LipmZmpLagPlant)."""

    diagram: Diagram
    plant: object
    stabilizer: object
    loggers: dict[str, VectorLogSink]

    def simulate(self, duration: float) -> Log:
        sim = Simulator(self.diagram)
        sim.Initialize()
        sim.AdvanceTo(duration)
        return collect_log(self.diagram, sim.get_context(), self.loggers, {"kind": "reduced"})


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
    ``hand_wrenches_fn(t)`` acting on the plant and measured by the ST. Logs plant and ST signals every ``dt``."""
    from pydrake.systems.primitives import ConstantVectorSource

    from lomanip.dynamics import omega as lipm_omega
    from lomanip.systems.reduced_models import HandWrenchSource, LipmZmpLagPlant
    from lomanip.systems.stabilizer import DcmStabilizer

    w = lipm_omega(com_height)
    b = DiagramBuilder()
    plant = b.AddNamedSystem(
        "plant", LipmZmpLagPlant(mass, com_height, rho_plant, plant_dt or dt, com0, com_vel0, zmp0=zmp_desired)
    )
    st_sys = b.AddNamedSystem("st", DcmStabilizer(st, dt, mass, w))
    hands = b.AddNamedSystem("hands", HandWrenchSource(hand_wrenches_fn))
    desired = {
        "com_desired": [*com_desired, com_height],
        "com_vel_desired": [0.0, 0.0, 0.0],
        "com_acc_desired": [0.0, 0.0, 0.0],
        "zmp_desired": list(zmp_desired),
        "kappa_desired": [kappa_desired],
        "gamma_desired": list(gamma_desired),
    }
    for name, value in desired.items():
        src = b.AddNamedSystem(f"pg_{name}", ConstantVectorSource(value))
        b.Connect(src.get_output_port(), st_sys.GetInputPort(name))
    for name in ("com", "com_vel", "zmp"):
        b.Connect(plant.GetOutputPort(name), st_sys.GetInputPort(name))
    b.Connect(hands.get_output_port(), st_sys.GetInputPort("hand_wrenches"))
    b.Connect(hands.get_output_port(), plant.GetInputPort("hand_wrenches"))
    b.Connect(st_sys.GetOutputPort("zmp_command"), plant.GetInputPort("zmp_command"))
    loggers = {}
    for name in ("com", "com_vel", "zmp", "dcm"):
        loggers[f"plant.{name}"] = LogVectorOutput(plant.GetOutputPort(name), b, publish_period=dt)
    for name in ("zmp_command", "dcm_error", "com_target", "dcm_target", "gamma_error", "gamma_error_low",
                 "gamma_error_high", "gamma_error_high_rate", "net_wrench", "com_acc_command"):
        loggers[f"st.{name}"] = LogVectorOutput(st_sys.GetOutputPort(name), b, publish_period=dt)
    return ReducedLoop(b.Build(), plant, st_sys, loggers)
