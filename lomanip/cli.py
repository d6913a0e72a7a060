"""Command line: ``lomanip list|plan|run|plot|compare|diagram|sweep|sweep-plot ...``.

Exit codes: 0 ran (and the robot stood); 3 ran and the robot fell (log, metrics and figures written); 4 ran and the
simulation diverged (blew up: a state no humanoid reaches, or the simulator failing amid one; metrics.json says
``diverged`` with ``fall_reason`` 'diverged', the log ends at its last plausible row, and a metric still beyond
plausibility is null); 2 bad input
(one line ``lomanip: error: ...`` on stderr, nothing written); 1 internal error (a bug: the traceback is saved to a
file the message names); 130 interrupted (Ctrl-C: the log so far is written, metrics.json says ``interrupted``);
143 terminated (SIGTERM, as a batch scheduler or ``timeout`` sends it: handled as Ctrl-C); 141 stdout closed by its
reader (``lomanip list | head -1``: the rest of the output is dropped quietly). Output that cannot be written (a full
or read-only device) is bad input: one line naming the file, exit 2.
"""

from __future__ import annotations

import argparse
import errno
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from pathlib import Path

from lomanip.config.paths import DIAGRAMS_DIR
from lomanip.config.scenario import dump_scenario, load_scenario
from lomanip.config.schema import ConfigError
from lomanip.diagram import build_closed_loop, simulate_planner
from lomanip.logs import Log
from lomanip.outputs import OutputDir, check_output_dir, check_output_file, check_writable_folder, replace_file
from lomanip.plots import COMPARE_CHANNELS, plot_compare, plot_plan, plot_run
from lomanip.progress import Progress
from lomanip.resolve import load_resolved
from lomanip.runner import run_scenario
from lomanip.sweep.engine import MAX_WORKERS_PER_CORE, SCHEDULER_TIMEOUT, run_sweep
from lomanip.sweep.plots import plot_sweep, study_summary

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT, EXIT_FELL, EXIT_DIVERGED, EXIT_INTERRUPTED = 0, 1, 2, 3, 4, 130
EXIT_PIPE, EXIT_TERMINATED = 128 + signal.SIGPIPE, 128 + signal.SIGTERM  # 141, 143: the shell's codes
# what an OSError says when the environment, not lomanip, refused a write or a read: bad input (one line, exit 2)
ENVIRONMENT_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C raises KeyboardInterrupt (so everything that cleans up on Ctrl-C does)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2 through ConfigError, like every other bad input)."""

    def error(self, message: str):
        raise ConfigError(f"{message} (see {self.prog} --help)")


def _load(name: str, sets: list[str], duration: float | None):
    return load_resolved(name, sets, duration)


def _stem(scenario: str) -> str:
    return Path(scenario).stem


def _out(args, default: str) -> str:
    """``--out`` as given, or ``default`` when it is not given; an empty ``--out`` is an error (it would otherwise
    write the default in the current directory without saying so)."""
    if args.out is None:
        return default
    if not args.out.strip():
        raise ConfigError(f"--out: empty; give a path (or leave --out out for the default {default})")
    return args.out


def cmd_plan(args) -> int:
    """Plan the CoM of a scenario with the PG alone (no robot) and plot it."""
    cfg = _load(args.scenario, args.set, args.duration)
    out = check_output_dir(_out(args, f"runs/{_stem(args.scenario)}_plan"), kind="plan")
    t0 = time.perf_counter()
    log = simulate_planner(cfg)
    wall = time.perf_counter() - t0
    with OutputDir(out, kind="plan") as staged:
        log.save(staged.path / "log.npz")
        (staged.path / "config.yaml").write_text(dump_scenario(cfg))
        plot_plan(log, staged.path / "plan.png", title=cfg.description)
        staged.commit()
    print(f"planned {cfg.duration:.1f} s in {wall:.2f} s wall; wrote {out / 'log.npz'} and {out / 'plan.png'}")
    return EXIT_OK


class _StopOnSignals:
    """While active, the first Ctrl-C or SIGTERM asks the simulation to stop (its log is kept; ``signal`` says which
    came); a second one interrupts at once."""

    def __init__(self):
        self.event = threading.Event()
        self.signal = None
        self._previous = {}

    def _handler(self, signum, frame):
        if self.event.is_set():
            raise Terminated if signum == signal.SIGTERM else KeyboardInterrupt
        self.signal = signum
        self.event.set()

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def exit_code(self) -> int:
        return EXIT_TERMINATED if self.signal == signal.SIGTERM else EXIT_INTERRUPTED


def cmd_run(args) -> int:
    """Simulate a scenario's closed loop and write log.npz, config.yaml, metrics.json and (unless --no-plot) the
    figures."""
    cfg = _load(args.scenario, args.set, args.duration)
    name = _stem(args.scenario)
    out = check_output_dir(_out(args, f"runs/{name}"), kind="run")
    progress = Progress(cfg.duration, name, "off" if args.quiet else ("bar" if args.progress else "auto"))
    with _StopOnSignals() as signals:
        _, m = run_scenario(cfg, out, progress=progress, plot=not args.no_plot, stop=signals.event)

    def shown(key: str, digits: int) -> str:  # a diverged run's metric may be null or absent
        return "null" if m.get(key) is None else f"{m[key]:.{digits}f}"

    status = (f"DIVERGED at {m['fall_time']:.3f} s ({m['divergence']})" if m["diverged"] else
              f"FELL at {m['fall_time']:.2f} s ({m['fall_reason']})" if m["fell"] else
              f"INTERRUPTED at {m['sim_time']:.2f} s" if m["interrupted"] else "no fall")
    print(f"{name}: {status}; dcm_error_rms {shown('dcm_error_rms', 4)} m, max tilt {shown('max_base_tilt_deg', 2)} "
          f"deg, real-time factor {shown('realtime_factor', 2)}; wrote {out}")
    if "object_final_error_m" in m:
        print(f"{cfg.object.kind}: final error {shown('object_final_error_m', 4)} m, max tilt "
              f"{shown('object_max_tilt_deg', 2)} deg, hand force error rms {shown('hand_force_err_rms', 2)} N")
    if m["interrupted"]:
        return signals.exit_code()
    return EXIT_DIVERGED if m["diverged"] else EXIT_FELL if m["fell"] else EXIT_OK


def cmd_plot(args) -> int:
    for path in plot_run(args.dir):
        print(path)
    return EXIT_OK


def cmd_compare(args) -> int:
    labels = args.labels.split(",") if args.labels is not None else [Path(d).name for d in args.dirs]
    if len(labels) != len(args.dirs):
        raise ConfigError(f"--labels: {len(labels)} labels for {len(args.dirs)} runs")
    if any(not label.strip() for label in labels):
        raise ConfigError(f"--labels: empty label in {args.labels!r}")
    default = Path(args.dirs[0]).parent / f"compare_{'_'.join(Path(d).name for d in args.dirs)}.png"
    out = check_output_file(_out(args, str(default)))
    logs = []
    for d in args.dirs:
        log = Log.load(d)
        log.require(COMPARE_CHANNELS, "lomanip compare", d)
        logs.append(log)
    print(plot_compare(logs, labels, out, title=" vs ".join(labels)))
    return EXIT_OK


def cmd_diagram(args) -> int:
    """Write the scenario's closed-loop diagram as Graphviz source, and render it when `dot` is installed."""
    cfg = _load(args.scenario, [], None)
    out = check_writable_folder(_out(args, "runs/diagrams"))
    if not 0 <= args.depth <= 10:
        raise ConfigError(f"--depth: must be in [0, 10], got {args.depth}")
    loop = build_closed_loop(cfg)
    stem = _stem(args.scenario)
    text = loop.diagram.GetGraphvizString(max_depth=args.depth)
    dot_path = replace_file(lambda p: p.write_text(text), out / f"{stem}.dot")
    print(dot_path)
    dot = shutil.which("dot")
    if dot is None:
        print("the `dot` program (Graphviz) is not installed, so only the source was written; to render it: "
              "apt-get update && apt-get install -y graphviz, then lomanip diagram again (or dot -Tsvg FILE.dot)")
        return EXIT_OK
    for fmt in ("svg", "png"):
        target = replace_file(lambda p: subprocess.run([dot, f"-T{fmt}", str(dot_path), "-o", str(p)], check=True,
                                                      capture_output=True), out / f"{stem}.{fmt}")
        print(target)
    return EXIT_OK


def _sweep_modules():
    """ConfigError with the install hint unless the optional ``sweep`` extra is installed (imported here only: every
    other command runs without it)."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
        import pandas  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as e:
        raise ConfigError(f"lomanip sweep needs dask, distributed, pandas and pyarrow ({e.name} is missing): "
                          "pip install 'lomanip[sweep]'") from e


def resolve_sweep_spec(name_or_path: str) -> Path:
    """A study's spec: a YAML path, or a name in diagrams/sweeps/."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") and p.is_file():
        return p
    candidate = DIAGRAMS_DIR / "sweeps" / f"{name_or_path}.yaml"
    if "/" not in name_or_path and candidate.is_file():
        return candidate
    names = sorted(f.stem for f in (DIAGRAMS_DIR / "sweeps").glob("*.yaml"))
    raise ConfigError(f"unknown study {name_or_path!r}: not a YAML file, and not one of diagrams/sweeps/ {names}")


def cmd_sweep(args) -> int:
    """Run a study (grid or random samples over config fields, several variants) on Dask into a Parquet table."""
    _sweep_modules()
    spec = resolve_sweep_spec(args.spec)
    out = Path(_out(args, f"runs/sweeps/{spec.stem}"))
    with _StopOnSignals() as signals:
        result = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler, keep_logs=args.keep_logs,
                           stop=signals.event)
    n = len(result.table)
    if result.interrupted:
        print(f"interrupted: {n} finished runs are in {result.path}; run the same command again to finish",
              file=sys.stderr)
        return signals.exit_code()
    print(f"{n} runs ({result.ran} run now, {result.skipped} already there) in {result.path}")
    if n:
        print(plot_sweep(out))
        for line in study_summary(out):
            print(f"  {line}")
    return EXIT_OK


def cmd_sweep_plot(args) -> int:
    """Draw a study's maps and summary from its folder's table (the folder must be a study's)."""
    _sweep_modules()
    path = None if args.out is None else check_output_file(_out(args, "DIR/sweep.png"))
    print(plot_sweep(args.dir, x=args.x or "", y=args.y or "", metric=args.metric or "", path=path))
    for line in study_summary(args.dir):
        print(f"  {line}")
    return EXIT_OK


def cmd_list(args) -> int:
    for path in sorted(DIAGRAMS_DIR.glob("*.yaml")):
        try:
            desc = load_scenario(path).description
        except ConfigError as e:
            desc = f"(invalid: {e})"
        print(f"{path.stem:28s} {desc}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="lomanip", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def scenario_options(p, what: str):
        p.add_argument("--out", help=f"output directory (default {what})")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override one config field by its dotted path (repeatable)")
        p.add_argument("--duration", type=float, help="override the duration [s]")

    p = sub.add_parser("plan", help="plan a scenario's CoM with the pattern generator alone and plot it")
    p.add_argument("scenario", nargs="?", default="plan_demo", help="scenario name in diagrams/ or a YAML path")
    scenario_options(p, "runs/NAME_plan")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("run", help="simulate a scenario's closed loop; writes log.npz, config.yaml, metrics.json")
    p.add_argument("scenario", help="scenario name in diagrams/ or a YAML path")
    scenario_options(p, "runs/NAME")
    shown = p.add_mutually_exclusive_group()
    shown.add_argument("--progress", action="store_true", help="a progress bar even when stderr is not a terminal")
    shown.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--no-plot", action="store_true", help="do not write the figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("plot", help="write the figures of a saved run or plan (from its log.npz alone)")
    p.add_argument("dir", help="a run directory (with log.npz)")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("compare", help="overlay saved runs (e.g. the full method and an ablation) in one figure")
    p.add_argument("dirs", nargs="+", help="run directories")
    p.add_argument("--labels", help="comma-separated labels (default: directory names)")
    p.add_argument("--out", help="output figure (.png, .pdf or .svg; default: beside the first run)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("diagram", help="write a scenario's Drake diagram as Graphviz (SVG/PNG if `dot` exists)")
    p.add_argument("scenario", help="scenario name in diagrams/ or a YAML path")
    p.add_argument("--out", help="output directory (default runs/diagrams)")
    p.add_argument("--depth", type=int, default=1, help="subsystem nesting depth to draw (default 1)")
    p.set_defaults(func=cmd_diagram)

    p = sub.add_parser("sweep", help="run a study (many runs over config fields, several variants) on Dask")
    p.add_argument("spec", help="a study spec: a YAML path, or a name in diagrams/sweeps/")
    p.add_argument("--out", help="the study's folder (default runs/sweeps/NAME): absent, empty or a study's; a rerun "
                                 "skips its finished runs")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="worker processes of the embedded Dask cluster (default: one "
                                                   f"per core, one thread each; at most {MAX_WORKERS_PER_CORE} per "
                                                   "core)")
    where.add_argument("--scheduler", help="a running Dask scheduler's address (tcp://HOST:8786, which must answer "
                                           f"within {SCHEDULER_TIMEOUT:g} s), or 'synchronous' (this process, one run "
                                           "at a time)")
    p.add_argument("--keep-logs", action="store_true", help="also write each run's log, config and metrics "
                                                             "(under OUT/runs/)")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("sweep-plot", help="draw a study's maps and summary from its table")
    p.add_argument("dir", help="a study's folder (with results.parquet)")
    p.add_argument("--x", help="parameter on the x axis (default: the spec's plot.x)")
    p.add_argument("--y", help="parameter on the y axis (default: the spec's plot.y)")
    p.add_argument("--metric", help="metric the colours show (default: the spec's plot.metric)")
    p.add_argument("--out", help="the figure's path: .png, .pdf or .svg (default DIR/sweep.png)")
    p.set_defaults(func=cmd_sweep_plot)

    p = sub.add_parser("list", help="list the scenarios in diagrams/")
    p.set_defaults(func=cmd_list)
    return parser


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def save_traceback() -> Path:
    """The current exception's traceback, in a file of its own under the temporary directory."""
    fd, name = tempfile.mkstemp(prefix=f"lomanip-traceback-{time.strftime('%Y%m%d-%H%M%S')}-", suffix=".txt")
    with open(fd, "w") as f:
        f.write(f"lomanip {' '.join(sys.argv[1:])}\n\n{traceback.format_exc()}")
    return Path(name)


def _terminate(signum, frame):
    raise Terminated


def _quiet_stdout(stream=None) -> None:
    """Send what is left of stdout's (or ``stream``'s) output to /dev/null (it cannot be written): Python's flush at
    exit then succeeds instead of printing an 'Exception ignored' message."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, (stream or sys.stdout).fileno())
    except (OSError, ValueError):  # no file descriptor: nothing to redirect
        pass
    finally:
        os.close(devnull)


def _say(text: str) -> None:
    """``text`` as a line on stderr; when stderr cannot be written (``2>/dev/full``) the line is lost, the exit
    code says what happened."""
    try:
        print(text, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        _quiet_stdout(sys.stderr)


def _open_streams() -> None:
    """A closed stdout or stderr (``2>&-``: Python then has None) becomes /dev/null, so that messages meant for
    stderr never land on stdout and no write crashes."""
    if sys.stdout is None:
        sys.stdout = open(os.devnull, "w")
    if sys.stderr is None:
        sys.stderr = open(os.devnull, "w")


def main(argv: list[str] | None = None) -> int:
    _open_streams()
    previous = signal.signal(signal.SIGTERM, _terminate) if threading.current_thread() is threading.main_thread() \
        else None
    try:
        args = build_parser().parse_args(argv)
        code = args.func(args)
        sys.stdout.flush()  # here, not at exit: a closed or full stdout is reported below
        return code
    except ConfigError as e:
        _say(f"lomanip: error: {_one_line(e)}")
        return EXIT_INPUT
    except Terminated:
        _say("lomanip: terminated")
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        _say("lomanip: interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # stdout's reader went away (| head): nothing more to say to anyone
        _quiet_stdout()
        return EXIT_PIPE
    except OSError as e:
        if e.errno not in ENVIRONMENT_ERRNOS:
            return _internal_error(e)
        where = e.filename if e.filename is not None else "stdout"
        if e.filename is None:
            _quiet_stdout()
        _say(f"lomanip: error: {where}: {e.strerror}")
        return EXIT_INPUT
    except Exception as e:  # a bug: say so in one line, keep the traceback in a file
        return _internal_error(e)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _internal_error(e: Exception) -> int:
    path = save_traceback()
    _say(f"lomanip: internal error (a bug, please report it): {type(e).__name__}: {_one_line(e)[:300]}; "
         f"the traceback is in {path}")
    return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
