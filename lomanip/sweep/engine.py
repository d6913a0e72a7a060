"""Running a study on Dask: each run one task, rows written as runs finish, finished runs never run again.

The scheduler is Dask's: an embedded ``LocalCluster`` by default (one worker process per core, one thread each),
any running scheduler by address (``tcp://host:8786``: the same code then runs on the workers of dask-jobqueue on
Slurm, or of a Kubernetes cluster), or ``"synchronous"``, Dask's synchronous scheduler in this process (for
debugging: a run's traceback is then this process's).
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from lomanip.config.schema import ConfigError, require
from lomanip.diagram.closed_loop import DIVERGED
from lomanip.outputs import check_output_dir, creating, replace_file
from lomanip.sweep import table as tbl
from lomanip.sweep.runs import Run, expand, load_spec
from lomanip.sweep.task import SINGLE_THREAD_ENV, run_task

SYNCHRONOUS = "synchronous"
TABLE_EVERY = 2.0  # s: results.parquet is rewritten at most this often while runs finish, and at the end

SCHEDULER_TIMEOUT = 5.0
"""Seconds to reach a running scheduler (``--scheduler tcp://HOST:PORT``) before the sweep is refused: a scheduler
that is up answers within a second, even across a cluster's network; nothing is written before it answers."""

MAX_WORKERS_PER_CORE = 4
"""Worker processes of the embedded cluster per core (``--workers``): each run is one single-threaded process, so
more than one per core only shares the cores, and each holds a robot model and a simulation in memory."""


def _cores() -> int:
    return len(os.sched_getaffinity(0)) or 1


def check_workers(workers: int | None, scheduler: str | None) -> None:
    """``--workers``: at least 1 and at most ``MAX_WORKERS_PER_CORE`` per core, and not with ``--scheduler``."""
    if workers is None:
        return
    if scheduler is not None:
        raise ConfigError("--workers and --scheduler: give one (the workers of a running scheduler are its own)")
    limit = MAX_WORKERS_PER_CORE * _cores()
    require(1 <= workers <= limit, "--workers", f"must be in [1, {limit}] (MAX_WORKERS_PER_CORE = "
            f"{MAX_WORKERS_PER_CORE} per core, {_cores()} cores here)", workers)


def check_scheduler(scheduler: str | None) -> None:
    """``--scheduler``: "synchronous", or a Dask address ``SCHEME://HOST:PORT`` of a scheme Dask connects over
    (its own parser, so that what passes here is what the client takes)."""
    if scheduler is None or scheduler == SYNCHRONOUS:
        return
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import backends

    schemes = sorted(set(backends) - {"inproc"})  # inproc: within one process, not a scheduler to reach
    allowed = (f"must be {SYNCHRONOUS!r} or a running Dask scheduler's address SCHEME://HOST:PORT (SCHEME one of "
               f"{schemes}, PORT in [1, 65535])")
    try:
        scheme, location = parse_address(scheduler, strict=True)
        host, port = parse_host_port(location)
    except (ValueError, TypeError):
        scheme, host, port = "", "", 0
    require(scheme in schemes and bool(host) and 1 <= port <= 65535, "--scheduler", allowed, scheduler)


@dataclass
class SweepResult:
    table: object  # pandas.DataFrame: one row per finished run, in the spec's run order
    ran: int  # runs executed by this call
    skipped: int  # runs whose rows were already in the folder
    interrupted: bool
    path: Path  # the table's file


def _done(row: dict | None, metrics: list[str]) -> bool:
    """A finished row counts when it has every metric the spec asks for (a spec that adds a metric reruns)."""
    return row is not None and all(m in row for m in metrics)


def _outcome(row: dict) -> str:
    if row["error"]:
        return f"error: {row['error'][:120]}"
    if row["fall_reason"] == DIVERGED:  # a simulation that blew up: not the controller's fall
        return f"diverged at {row['fall_time']:.3f} s"
    return f"fell at {row['fall_time']:.2f} s ({row['fall_reason']})" if row["fell"] else "stood"


class _Collector:
    """Receives finished rows: writes each (rows/ and the table), reports it, and decides whether to go on."""

    def __init__(self, out: Path, runs: list[Run], rows: dict, parameters, metrics, total: int, echo, on_row):
        self.out, self.runs, self.rows = out, runs, rows
        self.parameters, self.metrics = parameters, metrics
        self.total, self.count, self.echo, self.on_row = total, 0, echo, on_row
        self._written = -math.inf

    def write_table(self) -> Path:
        self._written = time.monotonic()
        return tbl.write_table(self.out, tbl.assemble(self.runs, self.rows, self.parameters, self.metrics))

    def __call__(self, run: Run, row: dict) -> None:
        row = dict(row, run=run.index, variant=run.variant, seed=run.seed, config_hash=run.config_hash, **run.point)
        tbl.write_row(self.out, row)
        self.rows[run.config_hash] = row
        self.count += 1
        now = time.monotonic()
        if now - self._written >= TABLE_EVERY:  # the rows/ files already keep every finished run
            self.write_table()
        self.echo(f"[{self.count}/{self.total}] {run.label()}: {_outcome(row)} ({row['wall_time']:.1f} s)")
        if self.on_row is not None:
            self.on_row(run, row)


def _local_cluster(workers: int | None, runs: int):
    """The embedded cluster: ``workers`` processes (default one per core), never more than there are ``runs``."""
    from distributed import LocalCluster

    n = min(workers or _cores(), runs)
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                        silence_logs=logging.WARNING, env=dict(SINGLE_THREAD_ENV))


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None, runs: int):
    """A Dask client of the scheduler at ``scheduler`` (ConfigError if it does not answer within
    ``SCHEDULER_TIMEOUT``), or of an embedded cluster of ``workers``; closed (and the cluster with it) at the end."""
    from distributed import Client

    if scheduler is None:
        cluster = _local_cluster(workers, runs)
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()
        return
    client = _connect(Client, scheduler)
    try:
        yield client
    finally:
        client.close()


def _connect(Client, scheduler: str):
    """``Client(scheduler)``, or a ConfigError when what is there does not answer as a Dask scheduler within
    SCHEDULER_TIMEOUT: refused, unreachable, a host that does not resolve, or a server of another protocol (one that
    never answers the handshake, or answers it with bytes Dask reads as a message of exabytes). The connection is
    made in a thread the command waits for at most SCHEDULER_TIMEOUT + 2 s, so that nothing the other end does
    holds the command (or its signals) longer."""
    made: dict = {}

    def connect():
        try:
            made["client"] = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
        except Exception as e:  # noqa: BLE001 -- whatever the address's other end makes Dask raise: judged below
            made["error"] = e
        except MemoryError as e:  # a length read from bytes that are not Dask's
            made["error"] = e

    thread = threading.Thread(target=connect, name="lomanip-scheduler-connect", daemon=True)
    thread.start()
    thread.join(SCHEDULER_TIMEOUT + 2.0)
    if "client" in made:
        return made["client"]
    why = ("no answer" if thread.is_alive() else
           f"{type(made['error']).__name__}: {' '.join(str(made['error']).split())[:160]}")
    raise ConfigError(f"--scheduler {scheduler}: no Dask scheduler answered within SCHEDULER_TIMEOUT = "
                      f"{SCHEDULER_TIMEOUT:g} s ({why}); start one (`dask scheduler`) or check the address")


def _run_distributed(client, todo: list[Run], collect, metrics, keep, stop) -> bool:
    """Submit every run, collect them as they finish; True if stopped early (``stop`` set, or Ctrl-C)."""
    from distributed import as_completed

    futures = {}
    try:
        for run in todo:
            fut = client.submit(run_task, run.config, run.seed, tuple(metrics), keep(run), pure=False,
                                key=f"lomanip-run-{run.index}-{run.config_hash}")
            futures[fut.key] = (fut, run)
        for fut in as_completed([f for f, _ in futures.values()]):
            run = futures[fut.key][1]
            try:
                row = fut.result()
            except Exception as e:  # noqa: BLE001 -- the cluster, not the run, failed (a run's own errors are rows)
                collect.echo(f"the cluster lost run {run.index} ({run.label()}): {type(e).__name__}: "
                             f"{' '.join(str(e).split())[:200]}; stopping (rerun to finish)")
                return True
            collect(run, row)
            if stop is not None and stop.is_set():
                return True
        return False
    except KeyboardInterrupt:
        return True
    finally:
        client.cancel([f for f, _ in futures.values()], force=True)


def _run_synchronous(todo: list[Run], collect, metrics, keep, stop) -> bool:
    import dask

    try:
        for run in todo:
            task = dask.delayed(run_task, pure=False)(run.config, run.seed, tuple(metrics), keep(run))
            collect(run, task.compute(scheduler=SYNCHRONOUS))
            if stop is not None and stop.is_set():
                return True
        return False
    except KeyboardInterrupt:
        return True


def _warn(text: str) -> None:
    print(text, file=sys.stderr)


def check_out(out: Path) -> None:
    """``--out``: absent (its nearest existing folder writable), empty, or a study's folder (``check_study_folder``)
    that no other sweep is writing to."""
    if not (out.exists() or out.is_symlink()):
        check_output_dir(out)  # what is absent: its nearest existing ancestor must be a writable folder
        return
    tbl.check_study_folder(out, "--out")
    lock = out / tbl.LOCK
    if lock.is_file():
        with _locked(lock, create=False):
            pass


@contextlib.contextmanager
def _locked(path: Path, create: bool = True):
    """Hold the study's lock file ``path`` (created if ``create``; else only tried, nothing written): ConfigError
    if another sweep holds it."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT if create else os.O_RDONLY, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            raise ConfigError(f"--out {path.parent}: another sweep is writing there (wait for it, or choose another "
                              "folder)") from e
        yield
    finally:
        os.close(fd)


def run_sweep(spec_path: str | Path, out: str | Path, workers: int | None = None, scheduler: str | None = None,
              keep_logs: bool = False, stop: threading.Event | None = None, on_row=None, echo=print,
              warn=_warn) -> SweepResult:
    """Run the study of ``spec_path`` into the folder ``out`` (see ``lomanip.sweep.table``), skipping the runs
    already there. ``workers``: processes of the embedded LocalCluster (default: one per core); ``scheduler``: a
    running scheduler's address, or "synchronous". ``stop``: a ``threading.Event`` that ends the sweep after the
    run in progress; ``on_row(run, row)`` is called as each run finishes; ``warn``: what is said of a row file that
    cannot be read (its run runs again).

    Everything is checked before anything is written: the arguments, the spec and every run's config, ``out``
    (``check_out``), and the scheduler (reached first)."""
    check_workers(workers, scheduler)
    check_scheduler(scheduler)
    spec_path = Path(spec_path)
    spec = load_spec(spec_path)
    out = Path(out)
    check_out(out)
    runs = expand(spec, spec_path.parent, progress=lambda done, total: warn(f"checking the study's runs: {done} of "
                                                                             f"{total}"))
    metrics = list(spec.metrics)
    rows = tbl.finished_rows(out, lambda path, why: warn(f"warning: {path}: a damaged row file ({why}); its run "
                                                         "runs again"))
    rows = {h: r for h, r in rows.items() if _done(r, metrics)}
    todo = [r for r in runs if r.config_hash not in rows]
    distributed = bool(todo) and scheduler != SYNCHRONOUS
    with _client(scheduler, workers, len(todo)) if distributed else contextlib.nullcontext() as client:
        with creating(out):
            out.mkdir(parents=True, exist_ok=True)
        with _locked(out / tbl.LOCK):
            return _run_locked(spec, spec_path, runs, rows, todo, out, client, keep_logs, stop, on_row, echo)


def _run_locked(spec, spec_path: Path, runs: list[Run], rows: dict, todo: list[Run], out: Path, client, keep_logs,
                stop, on_row, echo) -> SweepResult:
    tbl.remove_staged(out)
    replace_file(lambda p: p.write_text(spec_path.read_text(encoding="utf-8"), encoding="utf-8"), out / tbl.SPEC)
    parameters, metrics = spec.parameter_names(), list(spec.metrics)
    skipped = len(runs) - len(todo)
    echo(f"{spec.description or spec_path.stem}: {len(runs)} runs, {skipped} already in {out}, {len(todo)} to run")

    def keep(run: Run) -> str | None:
        if not keep_logs:
            return None
        return str((out / tbl.RUNS / f"{run.index:04d}-{run.variant}-{run.config_hash}").resolve())

    collect = _Collector(out, runs, rows, parameters, metrics, len(todo), echo, on_row)
    interrupted = False
    if todo:
        if client is None:
            interrupted = _run_synchronous(todo, collect, metrics, keep, stop)
        else:
            interrupted = _run_distributed(client, todo, collect, metrics, keep, stop)
    path = collect.write_table()
    frame = tbl.assemble(runs, rows, parameters, metrics)
    ok = frame[frame["error"] == ""]
    for m in metrics:
        if len(ok) and ok[m].isna().all():
            echo(f"warning: metric {m!r} is in no finished run's metrics.json (its column is empty)")
    return SweepResult(frame, collect.count, skipped, interrupted, path)
