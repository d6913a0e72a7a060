"""scripts/bench.py: the replay that separates the physics of the closed loop's motion from its controller."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop, build_plant_only

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import bench  # noqa: E402


def _final_state(diagram, plant, duration):
    sim = Simulator(diagram)
    sim.Initialize()
    sim.AdvanceTo(duration)
    return plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(sim.get_context()))


def test_the_replayed_plant_reproduces_the_closed_loops_physics_exactly():
    """The plant alone fed, from C++ sources, what the closed loop fed it at each plant step ends in the closed
    loop's state to the last bit: the replay's cost is the cost of the same physics."""
    cfg = load_scenario(resolve_scenario_path("step_in_place"))
    duration = 1.6  # into the first swing
    inputs = bench.record_plant_inputs(cfg, duration)
    loop = build_closed_loop(cfg)
    x_loop = _final_state(loop.diagram, loop.plant, duration)
    x_replay = _final_state(*build_plant_only(cfg, inputs), duration)
    x_hold = _final_state(*build_plant_only(cfg), duration)
    assert np.array_equal(x_replay, x_loop)
    assert np.abs(x_hold - x_loop).max() > 1e-3  # the closed loop did move the robot


def test_bench_reports_both_factors_their_ratio_and_the_blocks(tmp_path):
    out = tmp_path / "bench.json"
    assert bench.main(["--duration", "0.2", "--repeats", "1", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert not res["closed_loop_fell"]
    # the factors are sim time over the median walls, and the ratio the walls' ratio (one repeat: its own walls)
    assert res["plant_only_rtf"] == pytest.approx(0.2 / res["plant_only_walls_s"][0], rel=1e-12)
    assert res["closed_loop_rtf"] == pytest.approx(0.2 / res["closed_loop_walls_s"][0], rel=1e-12)
    assert res["plant_replay_rtf"] == pytest.approx(0.2 / res["plant_replay_walls_s"][0], rel=1e-12)
    assert res["closed_over_plant_wall_ratio"] == pytest.approx(res["plant_only_rtf"] / res["closed_loop_rtf"],
                                                                rel=1e-12)
    assert res["closed_over_plant_wall_ratio"] > 1.0  # the controller costs something
    blocks = res["block_median_us_per_tick"]
    assert blocks["st"] == pytest.approx(sum(v for k, v in blocks.items() if k.startswith("st.")))
    assert min(blocks[k] for k in ("ik", "est", "pg", "qp")) > 0.0


def test_the_plant_only_world_holds_the_object_and_its_grasp_and_replays_it_exactly():
    """The plant-only world is the closed loop's (the cart, its floor regions, the hands' bushings), so the replay
    reproduces a cart run's physics too; only external loads (test case 1's hand loads) have no replay."""
    cfg = load_scenario(resolve_scenario_path("cart_pushing"))
    duration = 0.3
    inputs = bench.record_plant_inputs(cfg, duration)
    loop = build_closed_loop(cfg)
    assert np.array_equal(_final_state(*build_plant_only(cfg, inputs), duration),
                          _final_state(loop.diagram, loop.plant, duration))
    assert bench.record_plant_inputs(load_scenario(resolve_scenario_path("test_case_1")), 0.01) is None


def test_bench_runs_the_controller_at_the_period_asked(tmp_path):
    out = tmp_path / "bench.json"
    assert bench.main(["--duration", "0.2", "--repeats", "1", "--controller-period", "0.005", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert res["controller_period_s"] == 0.005 and res["plant_time_step_s"] == 0.001
    assert not res["closed_loop_fell"]


def test_the_framework_floor_replays_each_blocks_first_result(tmp_path):
    """--floor: the closed loop with every block callback replaying its first result is cheaper than the real one
    and no cheaper than the plant alone; the callbacks are restored afterwards."""
    from lomanip.systems.block import Block
    from lomanip.timing import ReplayCallbacks

    out = tmp_path / "bench.json"
    assert bench.main(["--duration", "1.0", "--repeats", "1", "--floor", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert res["floor_rtf"] == pytest.approx(1.0 / res["floor_walls_s"][0], rel=1e-12)
    assert 1.0 < res["floor_over_plant_wall_ratio"] < res["closed_over_plant_wall_ratio"]
    assert Block.wrap_dispatcher is None  # the blocks made after it are not wrapped
    with ReplayCallbacks():
        loop = build_closed_loop(load_scenario(resolve_scenario_path("step_in_place")))
        _, info = loop.simulate(0.5)
    assert not info["fell"]  # holding its first commands, the robot stands
    assert Block.wrap_dispatcher is None
