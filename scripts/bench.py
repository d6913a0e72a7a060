#!/usr/bin/env python3
"""Benchmark: real-time factor of the plant alone and of the closed loop, in one process, and each block's cost.

    python scripts/bench.py [--duration 10] [--repeats 3] [--controller-period 0.005] [--json FILE]

Same model and contact settings for both: (1) the plant alone, its PD actuators holding the nominal posture; (2) the
closed loop stepping in place (diagrams/step_in_place.yaml), plant at sim.time_step (1 ms), controller at
controller.period (2 ms; ``--controller-period`` sets it).
Real-time factors are medians over the repeats; the ratio is of the median wall times (and, less sensitive to other
load on the machine, of the median CPU times of this process). A last closed-loop run with
every block's callbacks timed (lomanip.timing.BlockTimer) gives each block's median exclusive time per controller tick.

A third run separates the physics of the motion from the controller: the plant alone replaying, from C++
trajectory sources, the desired state and feed-forward torques the closed loop fed it at every plant step
(``plant_replay_rtf``; the robot steps as in the closed loop, with no Python in the loop).

``--floor`` adds the framework floor: the closed loop with every block's Python callback replaying its first result
(lomanip.timing.ReplayCallbacks), i.e. the diagram, its events, the crossings into Python and the plant at no cost
of Python computation (``floor_rtf``, ``floor_over_plant_wall_ratio``; the robot holds its first commands).

``--scenario NAME`` times another scenario's closed loop against its own world (the plant-only model is the closed
loop's plant, robot and object, but has no external loads: for scenarios with them the replay is skipped, null).
"""

import argparse
import json
import sys
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop, build_plant_only
from lomanip.overrides import apply_overrides
from lomanip.timing import BlockTimer, ReplayCallbacks


def plant_only_wall(cfg, duration: float, inputs=None) -> tuple[float, float]:
    """(wall, CPU) seconds of the plant alone simulating ``duration`` (holding the posture, or replaying
    ``inputs``)."""
    diagram, _ = build_plant_only(cfg, inputs)
    sim = Simulator(diagram)
    sim.Initialize()
    t0, c0 = time.perf_counter(), time.process_time()
    sim.AdvanceTo(duration)
    return time.perf_counter() - t0, time.process_time() - c0


def record_plant_inputs(cfg, duration: float):
    """Zero-order holds of the desired state and actuation the closed loop feeds its plant at each plant step, or
    None when the scenario applies external loads (the plant-only model has none: no replay of its physics)."""
    from pydrake.systems.framework import EventStatus
    from pydrake.trajectories import PiecewisePolynomial

    loop = build_closed_loop(cfg)
    if "loads" in loop.systems or "hand_loads" in loop.systems:
        return None
    sim = Simulator(loop.diagram)
    ctx = loop.plant.GetMyContextFromRoot(sim.get_context())
    ports = (loop.plant.get_desired_state_input_port(loop.robot.instance),
             loop.plant.get_actuation_input_port(loop.robot.instance))
    times, values = [], ([], [])

    def monitor(context):  # after each step: the inputs the next plant step will use
        times.append(context.get_time())
        for port, vals in zip(ports, values):
            vals.append(port.Eval(ctx).copy())
        return EventStatus.DidNothing()

    sim.set_monitor(monitor)
    sim.Initialize()
    sim.AdvanceTo(duration)
    t = np.array(times + [times[-1] + 1.0])
    return tuple(PiecewisePolynomial.ZeroOrderHold(t, np.array(v + [v[-1]]).T) for v in values)


def closed_loop_wall(cfg, duration: float) -> tuple[float, float, bool]:
    """(wall, CPU, fell) of the closed loop simulating ``duration`` (CPU time includes the loop's setup in
    ``simulate``, a few ms)."""
    loop = build_closed_loop(cfg)
    c0 = time.process_time()
    _, info = loop.simulate(duration)
    return info["wall_time"], time.process_time() - c0, info["fell"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="step_in_place")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--controller-period", type=float, metavar="SECONDS",
                    help="the controller period controller.period (default: the scenario's)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--floor", action="store_true", help="also time the closed loop with free Python blocks")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    sets = args.set + ([f"controller.period={args.controller_period!r}"] if args.controller_period is not None else [])
    cfg = apply_overrides(load_scenario(resolve_scenario_path(args.scenario)), sets)
    plant_walls, loop_walls, plant_cpu, loop_cpu, replay_walls, floor_walls = [], [], [], [], [], []
    fell = False
    replay = record_plant_inputs(cfg, args.duration)
    for _ in range(args.repeats):  # interleaved, so that machine noise hits all alike
        wall, cpu = plant_only_wall(cfg, args.duration)
        plant_walls.append(wall)
        plant_cpu.append(cpu)
        wall, cpu, f = closed_loop_wall(cfg, args.duration)
        loop_walls.append(wall)
        loop_cpu.append(cpu)
        fell |= f
        if replay is not None:
            replay_walls.append(plant_only_wall(cfg, args.duration, replay)[0])
        if args.floor:
            with ReplayCallbacks():
                floor_walls.append(closed_loop_wall(cfg, args.duration)[0])
    d = args.duration
    res = {
        "scenario": args.scenario,
        "duration_s": d,
        "plant_time_step_s": cfg.sim.time_step,
        "controller_period_s": cfg.controller.period,
        "contact": cfg.sim.contact,
        "plant_only_rtf": d / float(np.median(plant_walls)),
        "closed_loop_rtf": d / float(np.median(loop_walls)),
        "plant_replay_rtf": d / float(np.median(replay_walls)) if replay_walls else None,
        "closed_over_plant_wall_ratio": float(np.median(loop_walls) / np.median(plant_walls)),
        "closed_over_plant_cpu_ratio": float(np.median(loop_cpu) / np.median(plant_cpu)),
        "closed_loop_fell": fell,
        "plant_only_walls_s": plant_walls,
        "closed_loop_walls_s": loop_walls,
        "plant_only_cpu_s": plant_cpu,
        "closed_loop_cpu_s": loop_cpu,
        "plant_replay_walls_s": replay_walls,
    }
    if floor_walls:
        res["floor_rtf"] = d / float(np.median(floor_walls))
        res["floor_over_plant_wall_ratio"] = float(np.median(floor_walls) / np.median(plant_walls))
        res["floor_walls_s"] = floor_walls
    ticks = int(round(d / cfg.controller.period))
    with BlockTimer(cfg.controller.period) as timer:
        loop = build_closed_loop(cfg)
        loop.simulate(d)
    res["block_median_us_per_tick"] = timer.medians_us(ticks)
    res["python_controller_median_us_per_tick"] = sum(v for k, v in res["block_median_us_per_tick"].items()
                                                      if not k.startswith("st."))
    print(f"plant only: real-time factor {res['plant_only_rtf']:.2f}; closed loop ({args.scenario}): "
          f"{res['closed_loop_rtf']:.2f}; wall ratio closed / plant {res['closed_over_plant_wall_ratio']:.2f} "
          f"(CPU-time ratio {res['closed_over_plant_cpu_ratio']:.2f}); the plant replaying the closed loop's inputs: "
          + (f"{res['plant_replay_rtf']:.2f}" if replay_walls else "not measured (external loads)"))
    if floor_walls:
        print(f"the framework floor (Python blocks replaying their first results): real-time factor "
              f"{res['floor_rtf']:.2f}, wall ratio over the plant alone {res['floor_over_plant_wall_ratio']:.2f}")
    print(f"median exclusive time per {1000 * cfg.controller.period:g} ms tick [us]:")
    for k, v in sorted(res["block_median_us_per_tick"].items(), key=lambda kv: -kv[1]):
        print(f"  {k:20s} {v:7.1f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
