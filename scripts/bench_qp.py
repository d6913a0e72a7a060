#!/usr/bin/env python3
"""Benchmark of the foot wrench distribution QP (WrenchDistributor, OSQP): median solve time per tick.

    python scripts/bench_qp.py [--ticks 10000] [--json FILE]

Ticks come from the stepping-in-place plan of diagrams/plan_demo.yaml (feet, contact phases, reference ZMP), with the
net wrench randomised around it: ZMP + N(0, 1 cm), horizontal force N(0, 20 N), vertical m g + N(0, 30 N), yaw moment
N(0, 2 N m). Reported for the distributor as used (closed form when no inequality is active, OSQP otherwise) and with
OSQP forced on every tick, plus the share of ticks that needed OSQP and that were saturated.
"""

import argparse
import json
import sys
import time

import numpy as np

from lomanip.dynamics import GRAVITY
from lomanip.plan import ReferencePlan
from lomanip.resolve import load_resolved
from lomanip.robot import ankles_in_soles, load_robot_model
from lomanip.wrench_distribution import WrenchDistributor


def ticks(n: int, seed: int = 0):
    cfg = load_resolved("plan_demo")
    mass = cfg.robot.mass
    plan = ReferencePlan.from_config(cfg)
    rng = np.random.default_rng(seed)
    k_max = int(cfg.duration / plan.dt)
    out = []
    for i in range(n):
        k = i % k_max
        poses = np.stack([plan.feet["left"]["pose"][k], plan.feet["right"]["pose"][k]])
        contact = (plan.feet["left"]["contact"][k], plan.feet["right"]["contact"][k])
        z = plan.zmp[k] + rng.normal(0.0, 0.01, 2)
        f = np.array([rng.normal(0, 20), rng.normal(0, 20), mass * GRAVITY + rng.normal(0, 30)])
        n_o = np.cross(np.array([z[0], z[1], 0.0]), f) + np.array([0.0, 0.0, rng.normal(0, 2)])
        out.append((np.concatenate([n_o, f]), poses, contact))
    return cfg, out


def run(distributor, data):
    times = np.empty(len(data))
    saturated = 0
    for i, (w, poses, contact) in enumerate(data):
        t0 = time.perf_counter()
        sol = distributor.solve(w, poses, contact)
        times[i] = time.perf_counter() - t0
        saturated += sol.saturated
    return times, saturated


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=10000)
    ap.add_argument("--json", help="write the results to this file")
    args = ap.parse_args(argv)
    cfg, data = ticks(args.ticks)
    results = {}
    for name, always in (("as_used", False), ("osqp_every_tick", True)):
        wd = WrenchDistributor(cfg.qp, cfg.robot.sole_half_length, cfg.robot.sole_half_width, always_osqp=always,
                               ankle_offsets=ankles_in_soles(load_robot_model()))
        run(wd, data[:500])  # warm-up
        wd.osqp_calls = 0
        times, sat = run(wd, data)
        results[name] = {
            "median_us": float(np.median(times) * 1e6),
            "p90_us": float(np.percentile(times, 90) * 1e6),
            "max_us": float(times.max() * 1e6),
            "osqp_share": wd.osqp_calls / len(data),
            "saturated_share": sat / len(data),
        }
        r = results[name]
        print(f"{name:16s} median {r['median_us']:6.1f} us  p90 {r['p90_us']:6.1f} us  max {r['max_us']:7.1f} us  "
              f"OSQP on {100 * r['osqp_share']:5.1f} % of ticks, saturated {100 * r['saturated_share']:4.1f} %")
    results["ticks"] = len(data)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
