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
