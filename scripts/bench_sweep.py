#!/usr/bin/env python3
"""Benchmark: a study's throughput with 1 and with 2 Dask workers (one process each) on the same runs.

    python scripts/bench_sweep.py [--duration 4] [--repeats 1] [--json FILE]

The study is 8 runs of stepping in place (4 gains x 2 variants, ``--duration`` s each), run into a fresh folder
with a LocalCluster of 1, then of 2 workers (alternating over ``--repeats``). Throughput is runs per wall-clock
second of the whole ``run_sweep`` call (cluster start and stop included); the ratio is 2 workers over 1. The two
tables are checked to be identical (but for the wall times).
"""

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from lomanip.sweep.engine import run_sweep

SPEC = """
description: "bench: 4 gains x 2 variants, stepping in place"
scenario: step_in_place
duration: {duration}
variants:
  - {{name: full}}
  - {{name: no_compensation, set: [st.force_error_compensation=false]}}
grid:
  - {{name: kp, values: [1.0, 1.25, 1.5, 1.75]}}
assign:
  st.k_p: kp
metrics: [dcm_error_rms]
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=4.0, help="simulated seconds per run (default 4)")
    parser.add_argument("--repeats", type=int, default=1, help="sweeps per worker count (default 1)")
    parser.add_argument("--json", help="also write the results as JSON here")
    args = parser.parse_args()

    walls: dict[int, list[float]] = {1: [], 2: []}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "bench.yaml"
        spec.write_text(SPEC.format(duration=args.duration))
        for rep in range(args.repeats):
            for workers in (1, 2):
                t0 = time.perf_counter()
                result = run_sweep(spec, Path(tmp) / f"w{workers}_{rep}", workers=workers, echo=lambda s: None)
                walls[workers].append(time.perf_counter() - t0)
                tables[workers] = result.table.drop(columns="wall_time")
    same = tables[1].equals(tables[2])
    n = len(tables[1])
    thr = {w: n / statistics.median(v) for w, v in walls.items()}
    out = {"runs": n, "duration": args.duration, "wall_1_worker": walls[1], "wall_2_workers": walls[2],
           "throughput_1": thr[1], "throughput_2": thr[2], "ratio": thr[2] / thr[1], "tables_identical": same}
    print(f"{n} runs of {args.duration:g} s: 1 worker {statistics.median(walls[1]):.1f} s "
          f"({thr[1]:.3f} runs/s), 2 workers {statistics.median(walls[2]):.1f} s ({thr[2]:.3f} runs/s): "
          f"ratio {out['ratio']:.2f}; tables identical: {same}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
