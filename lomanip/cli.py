"""Command line: ``lomanip list|plan|run|plot|compare|diagram ...``."""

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
    """Simulate a scenario's closed loop and write log.npz, config.yaml, metrics.json and (unless --no-plot) the
    figures."""
    from lomanip.runner import run_scenario

    cfg = _load(args.scenario, args.set, args.duration)
    out = Path(args.out or f"runs/{Path(args.scenario).stem}")
    _, metrics = run_scenario(cfg, out, progress=not args.quiet)
    status = f"FELL at {metrics['fall_time']:.2f} s ({metrics['fall_reason']})" if metrics["fell"] else "no fall"
    print(f"{Path(args.scenario).stem}: {status}; dcm_error_rms {metrics['dcm_error_rms']:.4f} m, max tilt "
          f"{metrics['max_base_tilt_deg']:.2f} deg, real-time factor {metrics['realtime_factor']:.2f}; wrote {out}")
    if "cart_final_error_m" in metrics:
        print(f"cart: final error {metrics['cart_final_error_m']:.4f} m, max tilt {metrics['cart_max_tilt_deg']:.2f} deg, "
              f"hand force error rms {metrics['hand_force_err_rms']:.2f} N")
    if not args.no_plot:
        from lomanip.plots import plot_run

        for path in plot_run(out):
            print(path)
    return 0


def cmd_plot(args) -> int:
    from lomanip.plots import plot_run

    for path in plot_run(args.dir):
        print(path)
    return 0


def cmd_compare(args) -> int:
    from lomanip.logs import Log
    from lomanip.plots import plot_compare

    logs = [Log.load(d) for d in args.dirs]
    labels = args.labels.split(",") if args.labels else [Path(d).name for d in args.dirs]
    if len(labels) != len(logs):
        raise ConfigError(f"--labels: {len(labels)} labels for {len(logs)} runs")
    out = Path(args.out or Path(args.dirs[0]) / f"compare_{'_'.join(Path(d).name for d in args.dirs[1:])}.png")
    print(plot_compare(logs, labels, out, title=" vs ".join(labels)))
    return 0


def cmd_diagram(args) -> int:
    """Write the scenario's closed-loop diagram as Graphviz source, and render it when `dot` is installed."""
    import shutil
    import subprocess

    from lomanip.diagram import build_closed_loop

    cfg = _load(args.scenario, [], None)
    loop = build_closed_loop(cfg)
    out = Path(args.out or "runs/diagrams")
    out.mkdir(parents=True, exist_ok=True)
    stem = Path(args.scenario).stem
    dot_path = out / f"{stem}.dot"
    dot_path.write_text(loop.diagram.GetGraphvizString(max_depth=args.depth))
    print(dot_path)
    dot = shutil.which("dot")
    if dot is None:
        print("the `dot` program (Graphviz) is not installed, so only the source was written; to render it: "
              "apt-get update && apt-get install -y graphviz, then lomanip diagram again (or dot -Tsvg FILE.dot)")
        return 0
    for fmt in ("svg", "png"):
        target = out / f"{stem}.{fmt}"
        subprocess.run([dot, f"-T{fmt}", str(dot_path), "-o", str(target)], check=True)
        print(target)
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
    p.add_argument("--no-plot", action="store_true", help="do not write the figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("plot", help="write the figures of a saved run (from its log.npz alone)")
    p.add_argument("dir", help="a run directory (with log.npz)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("compare", help="overlay saved runs (e.g. the full method and an ablation) in one figure")
    p.add_argument("dirs", nargs="+", help="run directories")
    p.add_argument("--labels", help="comma-separated labels (default: directory names)")
    p.add_argument("--out", help="output PNG (default: in the first run's directory)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("diagram", help="write a scenario's Drake diagram as Graphviz (SVG/PNG if `dot` exists)")
    p.add_argument("scenario", help="scenario name in diagrams/ or a YAML path")
    p.add_argument("--out", help="output directory (default runs/diagrams)")
    p.add_argument("--depth", type=int, default=1, help="subsystem nesting depth to draw (default 1)")
    p.set_defaults(func=cmd_diagram)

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
