#!/usr/bin/env python3
"""Record every shipped scenario's log over its first seconds, and compare two such recordings array by array.

    python scripts/compare_logs.py record OUT [--duration 3] [--only NAME,...] [--set KEY=VALUE ...]
    python scripts/compare_logs.py compare OLD NEW [--tolerance 1e-9]

``record`` runs ``lomanip run NAME --duration D --no-plot`` for every scenario in diagrams/ (``lomanip plan`` for
the planner-only ``plan_demo``) into OUT/NAME. ``compare`` reads OLD/NAME/log.npz and NEW/NAME/log.npz for every NAME
in both and reports, per run, the channels whose values differ by more than ``tolerance`` x max(1, |value|) (the
largest such difference), the channels only one of them has, and a different number of ticks. Use it before and
after a change that must not change behaviour: record with the old code, record with the new, compare.

Exit status: 0 every run within the tolerance; 1 some run differs; 2 bad arguments.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np

from lomanip.config.paths import DIAGRAMS_DIR
from lomanip.logs import Log

PLANNER_ONLY = ("plan_demo",)


def record(out: Path, duration: float, only: list[str], sets: list[str]) -> int:
    names = only or sorted(p.stem for p in DIAGRAMS_DIR.glob("*.yaml"))
    failed = 0
    for name in names:
        target = out / name
        if name in PLANNER_ONLY:
            argv = ["plan", name, "--out", str(target), "--duration", str(duration)]
        else:
            argv = ["run", name, "--out", str(target), "--duration", str(duration), "--no-plot", "--quiet"]
        for item in sets:
            argv += ["--set", item]
        proc = subprocess.run([sys.executable, "-m", "lomanip.cli", *argv], capture_output=True, text=True)
        status = "ok" if proc.returncode in (0, 3) else f"exit {proc.returncode}: {proc.stderr.strip()[-300:]}"
        failed += status != "ok"
        print(f"{name}: {status}", flush=True)
    return 1 if failed else 0


def compare_logs(old: Log, new: Log, tolerance: float) -> list[str]:
    """What differs between two logs beyond ``tolerance`` x max(1, |value|), one line each."""
    out = []
    if old.time.size != new.time.size:
        out.append(f"{old.time.size} ticks -> {new.time.size}")
    n = min(old.time.size, new.time.size)
    for name in sorted(set(old.channels) | set(new.channels)):
        if name not in new.channels or name not in old.channels:
            out.append(f"{name}: only in the {'old' if name in old.channels else 'new'} log")
            continue
        a, b = old[name][:n], new[name][:n]
        if a.shape != b.shape:
            out.append(f"{name}: shape {a.shape} -> {b.shape}")
            continue
        excess = np.abs(a - b) - tolerance * np.maximum(1.0, np.abs(a))
        if np.any(excess > 0.0) or np.isnan(a).any() != np.isnan(b).any():
            k = np.unravel_index(np.nanargmax(np.abs(a - b)), a.shape)
            out.append(f"{name}: max |difference| {abs(a[k] - b[k]):.3g} at t = {old.time[k[0]]:.3f} s "
                       f"(value {a[k]:.6g})")
    return out


def compare(old: Path, new: Path, tolerance: float) -> int:
    different = 0
    for d in sorted(p for p in new.iterdir() if (p / "log.npz").is_file()):
        if not (old / d.name / "log.npz").is_file():
            continue
        lines = compare_logs(Log.load(old / d.name), Log.load(d), tolerance)
        different += bool(lines)
        print(f"{d.name}: " + ("; ".join(lines) if lines else f"every array within {tolerance:g}"))
    return 1 if different else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("record")
    r.add_argument("out", type=Path)
    r.add_argument("--duration", type=float, default=3.0)
    r.add_argument("--only", default="", help="comma-separated scenario names (default: all)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    c = sub.add_parser("compare")
    c.add_argument("old", type=Path)
    c.add_argument("new", type=Path)
    c.add_argument("--tolerance", type=float, default=1e-9)
    args = ap.parse_args(argv)
    if args.command == "record":
        return record(args.out, args.duration, [n for n in args.only.split(",") if n], args.set)
    for path in (args.old, args.new):
        if not path.is_dir():
            print(f"compare_logs: error: {path} is not a directory", file=sys.stderr)
            return 2
    return compare(args.old, args.new, args.tolerance)


if __name__ == "__main__":
    sys.exit(main())
