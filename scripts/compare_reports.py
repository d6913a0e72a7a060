#!/usr/bin/env python3
"""Compare two report directories (``scripts/report.py --out``) run by run: every scalar metric of each
``<label>/metrics.json`` present in both, and the falls.

    python scripts/compare_reports.py OLD NEW [--threshold 2]

Prints one line per run with the metrics that moved by more than ``--threshold`` percent (and any run whose fall
changed); exit 0. Use it before and after a change of defaults: what moved is what the change must explain.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


def scalar_metrics(path: Path) -> dict:
    m = json.loads(path.read_text())
    return {k: v for k, v in m.items() if isinstance(v, (int, float)) and not isinstance(v, bool)
            and k not in ("wall_time", "realtime_factor", "sim_time")} | {"fell": bool(m.get("fell"))}


def compare(old: Path, new: Path, threshold: float = 2.0) -> dict[str, list[str]]:
    """{label: [change, ...]} for the runs in both directories."""
    out = {}
    for d in sorted(p for p in new.iterdir() if (p / "metrics.json").is_file()):
        if not (old / d.name / "metrics.json").is_file():
            continue
        a, b = scalar_metrics(old / d.name / "metrics.json"), scalar_metrics(d / "metrics.json")
        changes = []
        if a["fell"] != b["fell"]:
            changes.append(f"fell {a['fell']} -> {b['fell']}")
        for k in sorted(set(a) & set(b) - {"fell"}):
            x, y = float(a[k]), float(b[k])
            if not (math.isfinite(x) and math.isfinite(y)) or x == y:
                continue
            rel = abs(y - x) / abs(x) * 100.0 if x != 0.0 else math.inf
            if rel > threshold:
                changes.append(f"{k} {x:.4g} -> {y:.4g} ({(y - x) / abs(x) * 100.0:+.0f} %)" if x else
                               f"{k} {x:.4g} -> {y:.4g}")
        out[d.name] = changes
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--threshold", type=float, default=2.0, help="percent (default 2)")
    args = ap.parse_args(argv)
    for path in (args.old, args.new):
        if not path.is_dir():
            print(f"compare_reports: error: {path} is not a directory", file=sys.stderr)
            return 2
    for label, changes in compare(args.old, args.new, args.threshold).items():
        print(f"{label}: " + ("; ".join(changes) if changes else f"all within {args.threshold:g} %"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
