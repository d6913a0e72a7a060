"""A study's results as a table: Parquet files read and written through pandas (pyarrow).

Parquet because the table is columns of numbers and a few strings that a user opens in one line
(``pandas.read_parquet``, or polars, DuckDB, R's arrow), typed (a fall is a boolean, a metric a float64) and small;
unlike CSV it keeps the types, and unlike one growing file it is written whole and atomically.

A study folder holds ``rows/<config_hash>.parquet``, one file per finished run written as it finishes (so an
interrupted sweep keeps every run it finished), and ``results.parquet``, the table: one row per finished run of the
spec, in the spec's run order, rewritten as runs finish (at most every 2 s) and at the end. The table depends only on the spec and the
simulations (not on the number of workers or the order runs finish), except its ``wall_time`` column, a
measurement.
"""

from __future__ import annotations

import os
from pathlib import Path

from lomanip.config.schema import ConfigError

RESULTS = "results.parquet"
ROWS = "rows"
HEAD = ["run", "variant"]
RUN_COLUMNS = ["seed", "config_hash", "fell", "fall_time", "fall_reason", "error"]


def columns(parameters: list[str], metrics: list[str]) -> list[str]:
    return HEAD + list(parameters) + RUN_COLUMNS + list(metrics) + ["wall_time"]


def _atomic_parquet(frame, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, path)


def write_row(out: Path, row: dict) -> None:
    """One finished run's row, as ``rows/<config_hash>.parquet``."""
    import pandas as pd

    folder = out / ROWS
    folder.mkdir(parents=True, exist_ok=True)
    _atomic_parquet(pd.DataFrame([row]), folder / f"{row['config_hash']}.parquet")


def finished_rows(out: Path) -> dict[str, dict]:
    """The rows already written under ``out``, by config hash."""
    import pandas as pd

    folder = Path(out) / ROWS
    rows = {}
    for f in sorted(folder.glob("*.parquet")) if folder.is_dir() else ():
        for row in pd.read_parquet(f).to_dict("records"):
            rows[row["config_hash"]] = row
    return rows


def assemble(runs, rows: dict[str, dict], parameters: list[str], metrics: list[str]):
    """The table of ``runs`` (in their order) that have a row in ``rows``; the run's index, variant and parameters
    come from the spec."""
    import pandas as pd

    cols = columns(parameters, metrics)
    records = []
    for run in runs:
        row = rows.get(run.config_hash)
        if row is None:
            continue
        record = dict(row)
        record.update({"run": run.index, "variant": run.variant, "seed": run.seed, **run.point})
        records.append({c: record.get(c) for c in cols})
    frame = pd.DataFrame(records, columns=cols)
    frame["run"] = frame["run"].astype("int64")
    frame["seed"] = frame["seed"].astype("int64")
    frame["fell"] = frame["fell"].astype("boolean")
    for c in parameters + ["fall_time"] + list(metrics) + ["wall_time"]:
        frame[c] = frame[c].astype("float64")
    for c in ("variant", "config_hash", "fall_reason", "error"):
        frame[c] = frame[c].astype("string")
    return frame


def write_table(out: Path, frame) -> Path:
    path = Path(out) / RESULTS
    _atomic_parquet(frame, path)
    return path


def read_table(out: str | Path):
    """``results.parquet`` of a study folder."""
    import pandas as pd

    path = Path(out) / RESULTS
    if not path.is_file():
        raise ConfigError(f"{out}: no {RESULTS} (run `lomanip sweep SPEC --out {out}` first)")
    return pd.read_parquet(path)
