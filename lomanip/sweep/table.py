"""A study's results as a table: Parquet files read and written through pandas (pyarrow).

Parquet because the table is columns of numbers and a few strings that a user opens in one line
(``pandas.read_parquet``, or polars, DuckDB, R's arrow), typed (a fall is a boolean, a metric a float64) and small;
unlike CSV it keeps the types, and unlike one growing file it is written whole and atomically.

A study folder holds ``rows/<config_hash>.parquet``, one file per finished run written as it finishes (so an
interrupted sweep keeps every run it finished), and ``results.parquet``, the table: one row per finished run of the
spec, in the spec's run order, rewritten as runs finish (at most every 2 s) and at the end. The table depends only on the spec and the
simulations (not on the number of workers or the order runs finish), except its ``wall_time`` column, a
measurement. Beside them: ``spec.yaml`` (the study's spec, copied), ``.lock``, ``runs/`` (``--keep-logs``) and the
figures and summary ``lomanip sweep-plot`` draws. A folder holding anything else is not a study's
(``check_study_folder``): no sweep writes into it. A row file that cannot be read is a cache lost, not an error:
``finished_rows`` names it, and its run runs again.
"""

from __future__ import annotations

import os
from pathlib import Path

from lomanip.config.schema import ConfigError
from lomanip.outputs import FIGURE_SUFFIXES
from lomanip.sweep.runs import load_spec

RESULTS = "results.parquet"
ROWS = "rows"
SPEC = "spec.yaml"
LOCK = ".lock"
RUNS = "runs"
FIGURE = "sweep.png"
SUMMARY = "summary.txt"
FOLDERS = (ROWS, RUNS)  # a study folder's sub-folders; its other entries are files
ENTRIES = (RESULTS, SPEC, LOCK, FIGURE, SUMMARY) + FOLDERS
HEAD = ["run", "variant"]
RUN_COLUMNS = ["seed", "config_hash", "fell", "fall_time", "fall_reason", "error"]


def columns(parameters: list[str], metrics: list[str]) -> list[str]:
    return HEAD + list(parameters) + RUN_COLUMNS + list(metrics) + ["wall_time"]


def split_columns(names) -> tuple[list[str], list[str]]:
    """The parameter and metric columns of a table's column ``names`` (between ``variant`` and ``seed``, between
    ``error`` and ``wall_time``); ValueError unless ``names`` are ``columns(parameters, metrics)`` with at least one
    parameter."""
    names = list(names)
    try:
        parameters = names[len(HEAD) : names.index(RUN_COLUMNS[0])]
        metrics = names[names.index(RUN_COLUMNS[-1]) + 1 : -1]
    except ValueError:
        raise ValueError(f"its columns are not a study's: {names[:12]}") from None
    if not parameters or names != columns(parameters, metrics):
        raise ValueError(f"its columns are not a study's: {names[:12]}")
    return parameters, metrics


def typed(frame, parameters: list[str], metrics: list[str]):
    """``frame`` with the table's column types (a fall a boolean, a number a float64, a name a string)."""
    frame["run"] = frame["run"].astype("int64")
    frame["seed"] = frame["seed"].astype("int64")
    frame["fell"] = frame["fell"].astype("boolean")
    for c in list(parameters) + ["fall_time"] + list(metrics) + ["wall_time"]:
        frame[c] = frame[c].astype("float64")
    for c in ("variant", "config_hash", "fall_reason", "error"):
        frame[c] = frame[c].astype("string")
    return frame


def _ours(name: str) -> bool:
    """Whether an entry's ``name`` is one a study folder holds: its files and folders, a figure (``lomanip
    sweep-plot DIR --out DIR/NAME.png``), or one of them being written (``.results.parquet.<pid>.tmp``)."""
    return (name in ENTRIES or Path(name).suffix.lower() in FIGURE_SUFFIXES
            or any(name.startswith(f".{e}.") or name.startswith(f".{Path(e).stem}.") for e in ENTRIES
                   if not e.startswith(".")))


def check_study_folder(path: str | Path, flag: str, write: bool = True) -> Path:
    """``path``, an existing folder, as a study's: readable (and, with ``write``, writable), holding only what a
    study folder holds, its ``spec.yaml`` a study's spec. ConfigError naming ``flag`` and ``path`` otherwise (an
    empty folder is a study's not begun)."""
    path = Path(path)
    where = f"{flag} {path}" if flag else str(path)
    if path.is_symlink() or not path.is_dir():
        raise ConfigError(f"{where}: exists and is not a folder; choose another {flag or 'folder'}")
    if not os.access(path, os.R_OK | os.X_OK):
        raise ConfigError(f"{where}: the folder cannot be read (its permissions)")
    if write and not os.access(path, os.W_OK | os.X_OK):
        raise ConfigError(f"{where}: the folder is not writable (its permissions)")
    entries = sorted(path.iterdir())
    for e in entries:
        if not _ours(e.name) or e.is_dir() != (e.name in FOLDERS):
            raise ConfigError(f"{where}: a non-empty folder that is not a study's ({e.name} is not a study's "
                              f"{'folder' if e.is_dir() else 'file'}); choose another {flag or 'folder'} or empty it")
    spec = path / SPEC
    if any(e.name != LOCK for e in entries) and not spec.is_file():
        raise ConfigError(f"{where}: a non-empty folder that is not a study's (no {SPEC}); choose another "
                          f"{flag or 'folder'} or empty it")
    if spec.is_file():
        try:
            load_spec(spec)
        except ConfigError as e:
            raise ConfigError(f"{where}: not a study's folder: its {SPEC} is not a study spec ({e})") from e
    return path


def _atomic_parquet(frame, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, path)


def remove_staged(out: Path) -> list[Path]:
    """Remove the Parquet files a killed sweep left half-written (``_atomic_parquet``'s ``.NAME.PID.tmp``, only
    sweeps write them: call it holding the study's lock); the paths removed."""
    found = list(Path(out).glob(f".{RESULTS}.*.tmp")) + list((Path(out) / ROWS).glob(".*.parquet.*.tmp"))
    for f in found:
        f.unlink(missing_ok=True)
    return found


def write_row(out: Path, row: dict) -> None:
    """One finished run's row, as ``rows/<config_hash>.parquet``."""
    import pandas as pd

    folder = out / ROWS
    folder.mkdir(parents=True, exist_ok=True)
    _atomic_parquet(pd.DataFrame([row]), folder / f"{row['config_hash']}.parquet")


def finished_rows(out: Path, damaged=None) -> dict[str, dict]:
    """The rows already written under ``out``, by config hash. A row file that cannot be read (damaged, truncated,
    not one run's row) is left out, and ``damaged(path, why)`` called with it."""
    import pandas as pd
    import pyarrow

    folder = Path(out) / ROWS
    rows = {}
    for f in sorted(folder.glob("*.parquet")) if folder.is_dir() else ():
        try:
            records = pd.read_parquet(f).to_dict("records")
            if len(records) != 1 or records[0].get("config_hash") != f.stem:
                raise ValueError(f"not the one row of the run {f.stem}")
        except (OSError, ValueError, pyarrow.ArrowException) as e:
            if damaged is not None:
                damaged(f, " ".join(str(e).split()).split(". ")[0][:200])
            continue
        rows[f.stem] = records[0]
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
    return typed(pd.DataFrame(records, columns=cols), parameters, metrics)


def write_table(out: Path, frame) -> Path:
    path = Path(out) / RESULTS
    _atomic_parquet(frame, path)
    return path


def read_table(out: str | Path):
    """``results.parquet`` of a study folder, with its columns and types checked (ConfigError naming the file)."""
    import pandas as pd
    import pyarrow

    path = Path(out) / RESULTS
    if not path.is_file():
        raise ConfigError(f"{out}: no {RESULTS} (run `lomanip sweep SPEC --out {out}` first)")
    try:
        frame = pd.read_parquet(path)
        return typed(frame, *split_columns(frame.columns))
    except (OSError, ValueError, TypeError, pyarrow.ArrowException) as e:
        raise ConfigError(f"{path}: not a study's table ({' '.join(str(e).split())[:200]}); rerun `lomanip sweep "
                          f"SPEC --out {out}` to write it again") from e
