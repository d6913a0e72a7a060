"""The one place that wires blocks into Drake Diagrams, one module per concern:

- ``setup``: what the controller knows before its first tick (robot, object, initial posture, reference plan);
- ``world``: the plant with the robot, its floor, the object and its grasp (shared with the plant-only benchmark);
- ``blocks``: blocks under one name each, wired by signal name, and the logging of the signals they declare;
- ``planner``: the pattern-generation half of Fig. 1 (ReferenceGenerator -> PreviewControlPG);
- ``closed_loop``: the whole of Fig. 1 around the simulated robot;
- ``reduced``: the stabilizer around its own reduced model of the robot.
"""

from lomanip.diagram.blocks import Blocks, BlockSpec, add_logging, collect_log, run_meta
from lomanip.diagram.closed_loop import FALL_CHECK_PERIOD, ClosedLoop, build_closed_loop
from lomanip.diagram.planner import Planner, add_pattern_generation, build_planner, simulate_planner
from lomanip.diagram.reduced import ReducedLoop, build_reduced_loop
from lomanip.diagram.setup import ScenarioSetup, grasp_configuration, hand_defaults, scenario_setup
from lomanip.diagram.world import World, add_world, build_plant_only

__all__ = [
    "FALL_CHECK_PERIOD", "BlockSpec", "Blocks", "ClosedLoop", "Planner", "ReducedLoop", "ScenarioSetup", "World",
    "add_logging", "add_pattern_generation", "add_world", "build_closed_loop", "build_planner", "build_plant_only",
    "build_reduced_loop", "collect_log", "grasp_configuration", "hand_defaults", "run_meta",
    "scenario_setup", "simulate_planner",
]
