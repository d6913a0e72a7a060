"""The pattern-generation half of Fig. 1 alone: ReferenceGenerator -> PreviewControlPG, logged at the PG period."""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder

from lomanip.config.scenario import ScenarioConfig
from lomanip.diagram.blocks import Blocks, add_logging, collect_log, run_meta
from lomanip.diagram.setup import scenario_setup
from lomanip.logs import Log
from lomanip.plan import ReferencePlan
from lomanip.preview import preview_gains
from lomanip.systems.logger import TickLogger
from lomanip.systems.pattern_generator import PreviewControlPG, initial_com
from lomanip.systems.reference import ReferenceGenerator


@dataclass
class Planner:
    cfg: ScenarioConfig  # the resolved scenario (lomanip.resolve)
    diagram: Diagram
    plan: ReferencePlan
    logger: TickLogger


def add_pattern_generation(blocks: Blocks, cfg: ScenarioConfig, plan: ReferencePlan) -> None:
    """Blocks ``ref`` (the plan) and ``pg`` (preview control on the ext-ZMP), wired; the PG's initial CoM is on the
    ext-ZMP it plans for at t = 0."""
    gains = preview_gains(cfg.controller.period, plan.omega, cfg.pg.horizon, cfg.pg.Q, cfg.pg.R)
    c0 = initial_com(plan.kappa[0], plan.gamma[0], plan.zmp[0], cfg.pg.kappa, cfg.pg.hand_wrenches)
    blocks.add("ref", ReferenceGenerator(plan))
    blocks.add("pg", PreviewControlPG(gains, plan.com_height, c0, cfg.pg.kappa, cfg.pg.hand_wrenches),
               {name: f"ref.{name}" for name in ("zmp_ref_horizon", "kappa_horizon", "gamma_horizon")})


def build_planner(cfg: ScenarioConfig) -> Planner:
    """ReferenceGenerator -> PreviewControlPG with every signal they declare logged (the PG's full set)."""
    setup = scenario_setup(cfg)
    blocks = Blocks(DiagramBuilder())
    add_pattern_generation(blocks, setup.cfg, setup.plan)
    blocks.connect()
    logger = add_logging(blocks, setup.cfg.controller.period, extra={"pg": PreviewControlPG.LOGGED_FULL})
    return Planner(setup.cfg, blocks.builder.Build(), setup.plan, logger)


def simulate_planner(cfg: ScenarioConfig, duration: float | None = None) -> Log:
    """Run the planning diagram for ``duration`` (default: the scenario's) and return its log."""
    planner = build_planner(cfg)
    cfg = planner.cfg
    sim = Simulator(planner.diagram)
    sim.Initialize()
    # the logger samples at the tick's update, which runs when time moves past the tick: step half a tick more
    sim.AdvanceTo((cfg.duration if duration is None else duration) + 0.5 * cfg.controller.period)
    return collect_log(planner.logger, run_meta(cfg, "planner"), planner.logger.GetMyContextFromRoot(sim.get_context()))
