"""Command line: ``lomanip plan|run|list ...``."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lomanip import config as cfgmod
from lomanip.config import ConfigError


def _load(name: str, sets: list[str], duration: float | None) -> cfgmod.ScenarioConfig:
    from lomanip.overrides import apply_overrides

    cfg = cfgmod.load_scenario(cfgmod.resolve_scenario_path(name))
    cfg = apply_overrides(cfg, sets)
    if duration is not None:
        cfg = apply_overrides(cfg, [f"duration={duration}"])
    return cfg


def cmd_plan(args) -> int:
    """Plan the CoM of a scenario with the PG alone (no robot) and plot it."""
    from lomanip.diagram import simulate_planner
    from lomanip.plots import plot_plan

    cfg = _load(args.scenario, args.set, args.duration)
    out = Path(args.out or f"runs/{Path(args.scenario).stem}_plan")
    t0 = time.perf_counter()
    log = simulate_planner(cfg)
    wall = time.perf_counter() - t0
    log.save(out / "log.npz")
    (out / "config.yaml").write_text(cfgmod.dump_scenario(cfg))
    png = plot_plan(log, out / "plan.png", title=cfg.description)
    print(f"planned {cfg.duration:.1f} s in {wall:.2f} s wall; wrote {out / 'log.npz'} and {png}")
    return 0


def cmd_run(args) -> int:
    """Simulate a scenario's closed loop and write log.npz, config.yaml and metrics.json."""
    from lomanip.runner import run_scenario

    cfg = _load(args.scenario, args.set, args.duration)
    out = Path(args.out or f"runs/{Path(args.scenario).stem}")
    _, metrics = run_scenario(cfg, out, progress=not args.quiet)
    status = f"FELL at {metrics['fall_time']:.2f} s ({metrics['fall_reason']})" if metrics["fell"] else "no fall"
    print(f"{Path(args.scenario).stem}: {status}; dcm_error_rms {metrics['dcm_error_rms']:.4f} m, max tilt "
          f"{metrics['max_base_tilt_deg']:.2f} deg, real-time factor {metrics['realtime_factor']:.2f}; wrote {out}")
    return 0


def cmd_list(args) -> int:
    for path in sorted(cfgmod.DIAGRAMS_DIR.glob("*.yaml")):
        try:
            desc = cfgmod.load_scenario(path).description
        except ConfigError as e:
            desc = f"(invalid: {e})"
        print(f"{path.stem:28s} {desc}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="lomanip", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("plan", help="plan a scenario's CoM with the pattern generator alone and plot it")
    p.add_argument("scenario", nargs="?", default="plan_demo", help="scenario name in diagrams/ or a YAML path")
    p.add_argument("--out", help="output directory (default runs/NAME_plan)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field")
    p.add_argument("--duration", type=float, help="override the duration [s]")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("run", help="simulate a scenario's closed loop; writes log.npz, config.yaml, metrics.json")
    p.add_argument("scenario", help="scenario name in diagrams/ or a YAML path")
    p.add_argument("--out", help="output directory (default runs/NAME)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field")
    p.add_argument("--duration", type=float, help="override the duration [s]")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("list", help="list the scenarios in diagrams/")
    p.set_defaults(func=cmd_list)

    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as e:
        print(f"lomanip: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
