"""Running a study on Dask: each run one task, rows written as runs finish, finished runs never run again.

The scheduler is Dask's: an embedded ``LocalCluster`` by default (one worker process per core, one thread each),
any running scheduler by address (``tcp://host:8786``: the same code then runs on the workers of dask-jobqueue on
Slurm, or of a Kubernetes cluster), or ``"synchronous"``, Dask's synchronous scheduler in this process (for
debugging: a run's traceback is then this process's).
"""

from __future__ import annotations

import fcntl
import logging
import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from lomanip.config.schema import ConfigError
from lomanip.sweep import table as tbl
from lomanip.sweep.runs import Run, expand, load_spec
from lomanip.sweep.task import SINGLE_THREAD_ENV, run_task

SYNCHRONOUS = "synchronous"
TABLE_EVERY = 2.0  # s: results.parquet is rewritten at most this often while runs finish, and at the end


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


def _local_cluster(workers: int | None):
    from distributed import LocalCluster

    n = workers or len(os.sched_getaffinity(0)) or 1
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                        silence_logs=logging.WARNING, env=dict(SINGLE_THREAD_ENV))


def _run_distributed(todo: list[Run], collect, metrics, keep, workers, scheduler, stop) -> bool:
    """Submit every run, collect them as they finish; True if stopped early (``stop`` set, or Ctrl-C)."""
    from distributed import Client, as_completed

    cluster = None if scheduler else _local_cluster(workers)
    client = Client(scheduler, timeout="30s") if scheduler else Client(cluster)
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
        client.close()
        if cluster is not None:
            cluster.close()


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


def run_sweep(spec_path: str | Path, out: str | Path, workers: int | None = None, scheduler: str | None = None,
              keep_logs: bool = False, stop: threading.Event | None = None, on_row=None, echo=print) -> SweepResult:
    """Run the study of ``spec_path`` into the folder ``out`` (see ``lomanip.sweep.table``), skipping the runs
    already there. ``workers``: processes of the embedded LocalCluster (default: one per core); ``scheduler``: a
    running scheduler's address, or "synchronous". ``stop``: a ``threading.Event`` that ends the sweep after the
    run in progress; ``on_row(run, row)`` is called as each run finishes."""
    if workers is not None and scheduler is not None:
        raise ConfigError("--workers and --scheduler: give one (the workers of a running scheduler are its own)")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers: must be >= 1, got {workers}")
    spec_path = Path(spec_path)
    spec = load_spec(spec_path)
    runs = expand(spec, spec_path.parent)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    lock = open(out / ".lock", "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        lock.close()
        raise ConfigError(f"--out {out}: another sweep is writing there (wait for it, or choose another folder)") from e
    try:
        return _run_locked(spec, spec_path, runs, out, workers, scheduler, keep_logs, stop, on_row, echo)
    finally:
        lock.close()


def _run_locked(spec, spec_path: Path, runs: list[Run], out: Path, workers, scheduler, keep_logs, stop, on_row,
                echo) -> SweepResult:
    (out / "spec.yaml").write_text(spec_path.read_text(encoding="utf-8"), encoding="utf-8")
    parameters, metrics = spec.parameter_names(), list(spec.metrics)
    rows = {h: r for h, r in tbl.finished_rows(out).items() if _done(r, metrics)}
    todo = [r for r in runs if r.config_hash not in rows]
    skipped = len(runs) - len(todo)
    echo(f"{spec.description or spec_path.stem}: {len(runs)} runs, {skipped} already in {out}, {len(todo)} to run")

    def keep(run: Run) -> str | None:
        if not keep_logs:
            return None
        return str((out / "runs" / f"{run.index:04d}-{run.variant}-{run.config_hash}").resolve())

    collect = _Collector(out, runs, rows, parameters, metrics, len(todo), echo, on_row)
    interrupted = False
    if todo:
        if scheduler == SYNCHRONOUS:
            interrupted = _run_synchronous(todo, collect, metrics, keep, stop)
        else:
            interrupted = _run_distributed(todo, collect, metrics, keep, workers, scheduler, stop)
    path = collect.write_table()
    frame = tbl.assemble(runs, rows, parameters, metrics)
    ok = frame[frame["error"] == ""]
    for m in metrics:
        if len(ok) and ok[m].isna().all():
            echo(f"warning: metric {m!r} is in no finished run's metrics.json (its column is empty)")
    return SweepResult(frame, collect.count, skipped, interrupted, path)
