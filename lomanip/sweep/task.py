"""One run of a study as a pure function: what a Dask worker executes.

``run_task(config, seed, metrics, keep_dir)`` loads the resolved scenario config (YAML text: the task carries
everything it needs, no file of the client's is read), simulates it and returns its row: fell, fall time and
reason, the chosen metrics, the wall time, and an error message when the run raised (the sweep goes on). The seed is
recorded; the simulation itself is deterministic (no random draw), so a run's row is a function of its config.
"""

from __future__ import annotations

import math
import time

from lomanip.config.scenario import load_scenario
from lomanip.runner import run_scenario

# the worker's own numerical libraries run one thread each: the scheduler gives one process per core
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _number(value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v


def run_task(config: str, seed: int, metrics: tuple[str, ...], keep_dir: str | None = None) -> dict:
    """The row of one run (see the module docstring). ``keep_dir``: where to write its log, config and metrics
    (``lomanip run``'s files), or None."""
    t0 = time.perf_counter()
    row = {"fell": None, "fall_time": math.nan, "fall_reason": "", "error": ""}
    row.update({m: math.nan for m in metrics})
    try:
        cfg = load_scenario(data=config)
        _, values = run_scenario(cfg, out=keep_dir)
        row["fell"] = bool(values.get("fell", False))
        row["fall_time"] = _number(values.get("fall_time"))
        row["fall_reason"] = str(values.get("fall_reason") or "")
        for m in metrics:  # a metric this run does not have (a window it did not reach) stays NaN
            if m in values:
                row[m] = _number(values[m])
    except Exception as e:  # noqa: BLE001 -- a run's failure is data: recorded in its row, the sweep goes on
        text = " ".join(str(e).split())
        row["error"] = f"{type(e).__name__}: {text[:500]}"
    row["wall_time"] = time.perf_counter() - t0
    return row
