#!/usr/bin/env python3
"""The Python work of one controller tick, counted: bytecode instructions per tick by module, the same on every
run and every machine (timings on a shared machine vary by +-15 % run to run; these counts do not).

    python scripts/tick_cost.py [--scenario step_in_place] [--ticks 50] [--set KEY=VALUE ...] [--json OUT]
                                [--against BASE.json]

It runs the scenario's closed loop twice from t = 0 under ``sys.settrace`` (opcode events), for ``ticks`` and for
``2 x ticks`` controller periods, and reports the difference divided by ``ticks``: what a tick costs in steady state
(building the loop, the first tick's checks and the log's writing cancel). ``--json`` writes {module: count};
``--against`` prints each module's change from such a file, e.g. one written by this script run on another checkout
(``PYTHONPATH=../old python scripts/tick_cost.py --json old.json``: it uses only ``load_scenario``,
``apply_overrides`` and ``build_closed_loop``). C++ (Drake, numpy) is not counted: this measures the Python layer,
whose calls dominate a tick's interpreter time.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from pathlib import Path

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.diagram import build_closed_loop
from lomanip.overrides import apply_overrides


def opcodes_by_module(loop, duration: float) -> collections.Counter:
    """{module file name: bytecode instructions executed} over one ``loop.simulate(duration)``."""
    counts = collections.Counter()

    def tracer(frame, event, arg):
        frame.f_trace_opcodes, frame.f_trace_lines = True, False
        key = Path(frame.f_code.co_filename).stem

        def local(frame, event, arg):
            if event == "opcode":
                counts[key] += 1
            return local

        return local

    sys.settrace(tracer)
    try:
        loop.simulate(duration)
    finally:
        sys.settrace(None)
    return counts


def per_tick(scenario: str, sets: list[str], ticks: int) -> tuple[dict[str, float], float]:
    """({module: instructions per tick}, the controller period) in steady state (see the module docstring)."""
    cfg = apply_overrides(load_scenario(resolve_scenario_path(scenario)), sets)
    loop = build_closed_loop(cfg)
    period = loop.cfg.controller.period if hasattr(loop.cfg, "controller") else loop.cfg.pg.dt
    loop.simulate(2 * period)  # the first simulation's one-time work (imports, caches) outside both windows
    short = opcodes_by_module(loop, ticks * period)
    long = opcodes_by_module(loop, 2 * ticks * period)
    return {k: (long[k] - short.get(k, 0)) / ticks for k in long}, period


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="step_in_place")
    p.add_argument("--ticks", type=int, default=50)
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--json", type=Path, help="write {module: instructions per tick} here")
    p.add_argument("--against", type=Path, help="a --json file to print each module's change from")
    args = p.parse_args(argv)
    if args.ticks < 1:
        p.error(f"--ticks must be >= 1, got {args.ticks}")
    try:
        base = json.loads(args.against.read_text()) if args.against else None
    except (OSError, ValueError) as e:
        p.error(f"--against {args.against}: {e}")
    try:
        counts, period = per_tick(args.scenario, args.sets, args.ticks)
    except ValueError as e:  # a ConfigError: an unknown scenario or a bad --set
        p.error(str(e))
    total = sum(counts.values())
    print(f"{args.scenario}: {total:.0f} Python bytecode instructions per {period * 1e3:g} ms tick"
          + (f" ({total / sum(base.values()) - 1:+.1%} against {args.against})" if base else ""))
    rows = sorted(set(counts) | set(base or ()), key=lambda k: -abs(counts.get(k, 0) - (base or {}).get(k, 0))
                  if base else -counts.get(k, 0))
    for k in rows:
        n = counts.get(k, 0.0)
        if base is None:
            print(f"{n:10.0f}  {k}")
        elif abs(n - base.get(k, 0.0)) >= 1.0:
            print(f"{n:10.0f}  {n - base.get(k, 0.0):+9.0f}  {k}")
    if args.json:
        args.json.write_text(json.dumps(counts, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
