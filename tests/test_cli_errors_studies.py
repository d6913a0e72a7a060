"""Bad input to ``lomanip sweep`` and ``lomanip sweep-plot``: each case exits 2 with one line naming the field or the
file, prints no traceback, and creates or changes nothing on disk (``cli_contract.assert_refused``). Besides the
cases: a damaged row file is reported and its run runs again, an unreachable scheduler is refused within its
timeout, and the bounds on what a study may ask for hold at their limits."""

import json
import math
import os
import shutil
import socket
import threading
import time
from pathlib import Path

import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("distributed")

from cli_contract import assert_refused, write_files  # noqa: E402
from lomanip.cli import main  # noqa: E402
from lomanip.config.schema import ConfigError  # noqa: E402
from lomanip.sweep.runs import study_metrics  # noqa: E402
from lomanip.sweep import expressions  # noqa: E402
from lomanip.sweep.engine import MAX_WORKERS_PER_CORE, SCHEDULER_TIMEOUT  # noqa: E402
from lomanip.sweep.table import RUN_COLUMNS, finished_rows  # noqa: E402

TINY = """description: "two gains, 0.2 s of standing"
scenario: stand
duration: 0.2
variants:
  - {name: full}
grid:
  - {name: kp, values: [1.0, 1.5]}
assign:
  st.k_p: kp
metrics: [dcm_error_rms]
"""
SYNC = ["--scheduler", "synchronous"]
DEEP = "(" * 5000 + "kp" + ")" * 5000
SPECS = {
    "deep_brackets.yaml": TINY.replace("st.k_p: kp", f"st.k_p: '{DEEP}'"),
    "deep_signs.yaml": TINY.replace("st.k_p: kp", "st.k_p: '" + "-" * 5000 + "kp'"),
    "long_chain.yaml": TINY.replace("st.k_p: kp", "st.k_p: '" + "+".join(["kp"] * 3000) + "'"),
    "long.yaml": TINY.replace("st.k_p: kp", "st.k_p: 'kp" + " + 0.0 * kp" * 1000 + "'"),
    "huge_literal.yaml": TINY.replace("st.k_p: kp", "st.k_p: '" + "9" * 5000 + " * kp'"),
    "metric_typo.yaml": TINY.replace("metrics: [dcm_error_rms]", "metrics: [dcm_error_rms, max_base_tilt]"),
    "metric_nested.yaml": TINY.replace("metrics: [dcm_error_rms]", "metrics: [force_phases]"),
    "plot_y_is_x.yaml": TINY + "plot: {x: kp, y: kp}\n",
    "variant_sets_assigned.yaml": TINY.replace("- {name: full}", "- {name: full, set: [st.k_p=3]}"),
    "set_twice.yaml": TINY + "set: [st.k_i=1, st.k_i=2]\n",
    "set_assigned.yaml": TINY + "set: [st.k_p=2]\n",
    "grid_interval.yaml": TINY.replace("values: [1.0, 1.5]}", "values: [1.0, 1.5], low: 0, high: 5}"),
    "grid_repeated.yaml": TINY.replace("values: [1.0, 1.5]", "values: [1.0, 1.0]"),
    "assign_spaced.yaml": TINY.replace("  st.k_p: kp", "  'st.k_p ': kp"),
    "random_values.yaml": TINY.replace("grid:\n  - {name: kp, values: [1.0, 1.5]}\n",
                                       "random: {samples: 2, parameters: [{name: kp, low: 1, high: 2, values: [3]}]}\n"),
}

# (id, argv, what the one line must name)
CASES = [
    # --out: absent, empty or a study's folder; nothing else
    ("studies-out-user-spec", ["sweep", "tiny.yaml", "--out", "userdir", *SYNC],
     "--out userdir: not a study's folder: its spec.yaml is not a study spec (userdir/spec.yaml: mine: unknown field"),
    ("studies-out-run-output", ["sweep", "tiny.yaml", "--out", "rundir", *SYNC],
     "--out rundir: a non-empty folder that is not a study's (config.yaml is not a study's file)"),
    ("studies-out-arbitrary-files", ["sweep", "tiny.yaml", "--out", "notes", *SYNC],
     "--out notes: a non-empty folder that is not a study's (notes.txt is not a study's file)"),
    ("studies-out-foreign-subfolder", ["sweep", "tiny.yaml", "--out", "study_extra", *SYNC],
     "--out study_extra: a non-empty folder that is not a study's (mine is not a study's folder)"),
    ("studies-out-no-spec", ["sweep", "tiny.yaml", "--out", "t_foreign_nospec", *SYNC],
     "--out t_foreign_nospec: a non-empty folder that is not a study's (no spec.yaml)"),
    ("studies-out-file", ["sweep", "tiny.yaml", "--out", "afile.txt", *SYNC],
     "--out afile.txt: exists and is not a folder"),
    ("studies-out-under-file", ["sweep", "tiny.yaml", "--out", "afile.txt/sub", *SYNC],
     "--out afile.txt/sub: afile.txt is a file, not a directory"),
    # sweep-plot: a study's folder, a table that reads, a figure path
    ("studies-plot-truncated", ["sweep-plot", "t_truncated"], "t_truncated/results.parquet: not a study's table"),
    ("studies-plot-random-bytes", ["sweep-plot", "t_random"], "t_random/results.parquet: not a study's table"),
    ("studies-plot-foreign-table", ["sweep-plot", "t_foreign"],
     "t_foreign/results.parquet: not a study's table (its columns are not a study's: ['a', 'b'])"),
    ("studies-plot-run-folder", ["sweep-plot", "rundir"], "rundir: a non-empty folder that is not a study's"),
    ("studies-plot-user-spec", ["sweep-plot", "userdir"], "userdir: not a study's folder"),
    ("studies-plot-file", ["sweep-plot", "afile.txt"], "afile.txt: exists and is not a folder"),
    ("studies-plot-missing", ["sweep-plot", "nowhere"], "nowhere: no results.parquet"),
    ("studies-plot-out-missing-folder", ["sweep-plot", "study", "--out", "newfolder/"],
     "--out newfolder: must end in one of ['.png', '.pdf', '.svg']"),
    ("studies-plot-out-folder", ["sweep-plot", "study", "--out", "notes"], "--out notes: must end in one of"),
    ("studies-plot-out-directory", ["sweep-plot", "study", "--out", "adir.png"],
     "--out adir.png: exists and is not a file"),
    ("studies-plot-out-under-file", ["sweep-plot", "study", "--out", "afile.txt/m.png"], "afile.txt is a file"),
    ("studies-plot-same-axes", ["sweep-plot", "study", "--x", "kp", "--y", "kp"], "--y kp: the same parameter as --x"),
    ("studies-plot-spec-edited", ["sweep-plot", "t_edited"],
     "t_edited/spec.yaml: plot.x gain: not a parameter of this study's table (['kp'])"),
    ("studies-plot-metric-is-parameter", ["sweep-plot", "study", "--metric", "kp"],
     "--metric kp: not a metric of the table (['dcm_error_rms'])"),
    # --scheduler and --workers
    ("studies-scheduler-not-url", ["sweep", "tiny.yaml", "--out", "fresh", "--scheduler", "notaurl"],
     "--scheduler: must be 'synchronous' or a running Dask scheduler's address SCHEME://HOST:PORT"),
    ("studies-scheduler-http", ["sweep", "tiny.yaml", "--out", "fresh", "--scheduler", "http://x"], "got 'http://x'"),
    ("studies-scheduler-no-port", ["sweep", "tiny.yaml", "--out", "fresh", "--scheduler", "tcp://localhost"],
     "--scheduler: must be"),
    ("studies-scheduler-port-range", ["sweep", "tiny.yaml", "--out", "fresh", "--scheduler", "tcp://localhost:99999"],
     "PORT in [1, 65535]), got 'tcp://localhost:99999'"),
    ("studies-scheduler-unreachable", ["sweep", "tiny.yaml", "--out", "fresh", "--scheduler", "tcp://127.0.0.1:1"],
     f"--scheduler tcp://127.0.0.1:1: no Dask scheduler answered within SCHEDULER_TIMEOUT = {SCHEDULER_TIMEOUT:g} s"),
    ("studies-workers-many", ["sweep", "tiny.yaml", "--out", "fresh", "--workers", "100000"],
     f"--workers: must be in [1, {MAX_WORKERS_PER_CORE * len(os.sched_getaffinity(0))}] (MAX_WORKERS_PER_CORE = "
     f"{MAX_WORKERS_PER_CORE} per core"),
    ("studies-workers-negative", ["sweep", "tiny.yaml", "--out", "fresh", "--workers", "-3"], "got -3"),
    # the spec: bounds on its expressions, its metrics and its map
    ("studies-assign-deep-brackets", ["sweep", "s/deep_brackets.yaml", "--out", "fresh"],
     "assign.st.k_p: '" + DEEP[:57] + "...' nests 5000 levels (brackets and operators); at most "
     "MAX_EXPRESSION_DEPTH = 100"),
    ("studies-assign-deep-signs", ["sweep", "s/deep_signs.yaml", "--out", "fresh"],
     "nests 5000 levels (brackets and operators); at most MAX_EXPRESSION_DEPTH = 100"),
    ("studies-assign-long-chain", ["sweep", "s/long_chain.yaml", "--out", "fresh"],
     "chains 2999 operators, nested too deeply for Python's parser; at most MAX_EXPRESSION_DEPTH = 100 levels"),
    ("studies-assign-long", ["sweep", "s/long.yaml", "--out", "fresh"],
     "has 11002 characters; at most MAX_EXPRESSION_LENGTH = 10000"),
    ("studies-assign-huge-literal", ["sweep", "s/huge_literal.yaml", "--out", "fresh"],
     "is not an expression (Exceeds the limit (4300 digits)"),
    ("studies-variant-sets-assigned", ["sweep", "s/variant_sets_assigned.yaml", "--out", "fresh"],
     "variants[0].set[0]: sets st.k_p, which assign sets for every run"),
    ("studies-set-twice", ["sweep", "s/set_twice.yaml", "--out", "fresh"], "set[1]: sets st.k_i again (set[0] sets it)"),
    ("studies-set-assigned", ["sweep", "s/set_assigned.yaml", "--out", "fresh"], "set[0]: sets st.k_p, which assign"),
    ("studies-grid-interval", ["sweep", "s/grid_interval.yaml", "--out", "fresh"], "grid[0]: takes values, not low"),
    ("studies-grid-repeated", ["sweep", "s/grid_repeated.yaml", "--out", "fresh"], "grid[0].values: must be distinct"),
    ("studies-assign-spaced", ["sweep", "s/assign_spaced.yaml", "--out", "fresh"], "assign[0]: must be a field's dotted"),
    ("studies-random-values", ["sweep", "s/random_values.yaml", "--out", "fresh"],
     "random.parameters[0].values: must be empty"),
    ("studies-metric-unknown", ["sweep", "s/metric_typo.yaml", "--out", "fresh"],
     "s/metric_typo.yaml: metrics[1]: must be a metric of a run's metrics.json (did you mean 'max_base_tilt_deg'?)"),
    ("studies-metric-nested", ["sweep", "s/metric_nested.yaml", "--out", "fresh"],
     "metrics[0]: must be a metric of a run's metrics.json"),
    ("studies-plot-y-is-x", ["sweep", "s/plot_y_is_x.yaml", "--out", "fresh"],
     "s/plot_y_is_x.yaml: plot.y: must differ from plot.x"),
]


def _study(root: Path, name: str) -> Path:
    """A copy of the finished study under ``root``."""
    return Path(shutil.copytree(root / "study", root / name))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A folder with a finished tiny study, copies of it with a damaged or foreign table, a run's output, a user's
    folders and files, and bad study specs."""
    root = tmp_path_factory.mktemp("studies")
    (root / "tiny.yaml").write_text(TINY)
    cwd = os.getcwd()
    os.chdir(root)
    try:
        assert main(["sweep", "tiny.yaml", "--out", "study", *SYNC]) == 0
        assert main(["run", "stand", "--duration", "0.2", "--out", "rundir", "--quiet", "--no-plot"]) == 0
    finally:
        os.chdir(cwd)
    table = (root / "study" / "results.parquet").read_bytes()
    _study(root, "t_truncated")
    (root / "t_truncated" / "results.parquet").write_bytes(table[: len(table) // 2])
    _study(root, "t_random")
    (root / "t_random" / "results.parquet").write_bytes(os.urandom(len(table)))
    (root / "t_foreign").mkdir()
    shutil.copy(root / "study" / "spec.yaml", root / "t_foreign")
    pd.DataFrame({"a": [1.0, 2.0], "b": ["x", "y"]}).to_parquet(root / "t_foreign" / "results.parquet")
    (root / "t_foreign_nospec").mkdir()
    shutil.copy(root / "t_foreign" / "results.parquet", root / "t_foreign_nospec")
    _study(root, "t_edited")  # its spec renamed the parameter after the table was written
    (root / "t_edited" / "spec.yaml").write_text(TINY.replace("kp", "gain") + "plot: {x: gain}\n")
    _study(root, "study_extra")
    (root / "study_extra" / "mine").mkdir()
    (root / "userdir").mkdir()
    (root / "userdir" / "spec.yaml").write_text("mine: 1\n")
    (root / "notes").mkdir()
    (root / "notes" / "notes.txt").write_text("mine\n")
    (root / "afile.txt").write_text("not a study\n")
    (root / "adir.png").mkdir()
    write_files(root / "s", SPECS)
    return root


@pytest.mark.parametrize("argv,names", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_to_a_study_exits_2_with_one_line_and_touches_nothing(workdir, argv, names, capfd):
    assert_refused(workdir, argv, names, capfd)


def test_an_unreachable_scheduler_is_refused_within_its_timeout_before_anything_is_written(workdir, capfd):
    """Dask's client waits SCHEDULER_TIMEOUT for the scheduler (it once waited 30 s, then reported a bug and left
    ``.lock`` and ``spec.yaml`` in the study's folder)."""
    t0 = time.perf_counter()
    assert_refused(workdir, ["sweep", "tiny.yaml", "--out", "later", "--scheduler", "tcp://127.0.0.1:2"],
                   "--scheduler tcp://127.0.0.1:2: no Dask scheduler answered", capfd)
    elapsed = time.perf_counter() - t0
    assert SCHEDULER_TIMEOUT - 0.5 < elapsed < SCHEDULER_TIMEOUT + 3.0, elapsed
    assert not (workdir / "later").exists()


@pytest.mark.parametrize("reply", [None, b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n"],
                         ids=["silent", "another-protocol"])
def test_a_server_that_is_not_a_dask_scheduler_is_refused_within_its_timeout(workdir, capfd, reply):
    """Something that accepts the connection but never answers Dask's handshake (it once held the command, and its
    SIGTERM, for as long as it stayed), or answers it with bytes Dask reads as a message of exabytes (a
    MemoryError, reported as a bug)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    held = []

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if reply is not None:
                conn.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    t0 = time.perf_counter()
    try:
        assert_refused(workdir, ["sweep", "tiny.yaml", "--out", "later", "--scheduler", address],
                       f"--scheduler {address}: no Dask scheduler answered", capfd)
    finally:
        server.close()
        for conn in held:
            conn.close()
    assert time.perf_counter() - t0 < SCHEDULER_TIMEOUT + 4.0
    assert not (workdir / "later").exists()


def test_a_damaged_row_file_is_named_and_its_run_runs_again(workdir, tmp_path, capfd):
    """One row file truncated and one of random bytes (a cache, not the truth): each is one warning line on stderr
    naming its path, both runs run again, the study completes with the table it had, and the files read again."""
    out = Path(shutil.copytree(workdir / "study", tmp_path / "study"))
    before = pd.read_parquet(out / "results.parquet")
    truncated, scrambled = sorted((out / "rows").glob("*.parquet"))
    truncated.write_bytes(truncated.read_bytes()[:100])
    scrambled.write_bytes(os.urandom(3000))
    staged = [out / ".results.parquet.12345.tmp", out / "rows" / f".{truncated.name}.12345.tmp"]
    for f in staged:  # what a killed sweep leaves: still a study's folder, and cleaned by the next sweep
        f.write_bytes(b"left by a killed sweep")
    assert main(["sweep-plot", str(out), "--out", str(out / "by_kp.pdf")]) == 0  # and so is one with its figures
    capfd.readouterr()
    assert main(["sweep", str(workdir / "tiny.yaml"), "--out", str(out), *SYNC]) == 0
    std, err = capfd.readouterr()
    warnings = err.strip().splitlines()
    assert len(warnings) == 2, err
    for line, path in zip(warnings, (truncated, scrambled)):
        assert line.startswith(f"warning: {path}: a damaged row file (") and line.endswith("its run runs again")
    assert "2 runs (2 run now, 0 already there)" in std and "Traceback" not in std + err
    assert set(finished_rows(out)) == {truncated.stem, scrambled.stem}
    assert not any(f.exists() for f in staged)
    after = pd.read_parquet(out / "results.parquet")
    pd.testing.assert_frame_equal(after.drop(columns="wall_time"), before.drop(columns="wall_time"))
    # and a rerun finds both rows whole
    assert main(["sweep", str(workdir / "tiny.yaml"), "--out", str(out), *SYNC]) == 0
    std, err = capfd.readouterr()
    assert err == "" and "2 runs (0 run now, 2 already there)" in std


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads and writes whatever the permissions say")
def test_a_read_only_or_unreadable_study_folder_is_one_line(workdir, tmp_path, capfd):
    out = Path(shutil.copytree(workdir / "study", tmp_path / "locked"))
    try:
        out.chmod(0o555)
        assert_refused(tmp_path, ["sweep", str(workdir / "tiny.yaml"), "--out", "locked", *SYNC],
                       "--out locked: the folder is not writable", capfd)
        out.chmod(0o000)
        assert_refused(tmp_path, ["sweep-plot", "locked"], "locked: the folder cannot be read", capfd)
    finally:
        out.chmod(0o755)


def test_what_the_permissions_refuse_is_refused_before_anything_is_written(workdir, tmp_path, monkeypatch, capfd):
    """The same refusals as the permissions give them (as root, which the test above cannot be): the folder's
    access as the operating system would answer it for another user."""
    out = Path(shutil.copytree(workdir / "study", tmp_path / "locked"))
    access = os.access
    denied = {"mode": 0}

    def as_another_user(path, mode, *args, **kwargs):
        if Path(path).resolve() == out.resolve() and mode & denied["mode"]:
            return False
        return access(path, mode, *args, **kwargs)

    monkeypatch.setattr(os, "access", as_another_user)
    denied["mode"] = os.W_OK
    assert_refused(tmp_path, ["sweep", str(workdir / "tiny.yaml"), "--out", "locked", *SYNC],
                   "--out locked: the folder is not writable", capfd)
    assert_refused(tmp_path, ["sweep-plot", "locked"], "locked: the folder is not writable", capfd)
    denied["mode"] = os.R_OK
    assert_refused(tmp_path, ["sweep-plot", "locked"], "locked: the folder cannot be read", capfd)


def test_every_number_a_run_reports_is_a_study_metric(workdir):
    """study_metrics() holds every number at the top level of a real run's metrics.json (but the table's own columns),
    so that a study is never refused a metric a run has."""
    metrics = json.loads((workdir / "rundir" / "metrics.json").read_text())
    numbers = {k for k, v in metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    numbers -= set(RUN_COLUMNS) | {"wall_time"}
    assert numbers and numbers <= set(study_metrics()), numbers - set(study_metrics())


def test_an_expression_at_the_depth_limit_evaluates_and_one_level_more_is_refused():
    """A sum of n terms nests n - 1 levels; a bracket one level."""
    limit = expressions.MAX_EXPRESSION_DEPTH
    at_limit = expressions.parse("+".join(["kp"] * (limit + 1)), ["kp"], "assign.x")
    assert expressions.evaluate(at_limit, {"kp": 0.5}, "assign.x") == 0.5 * (limit + 1)
    with pytest.raises(ConfigError, match=f"nests {limit + 1} levels"):
        expressions.parse("+".join(["kp"] * (limit + 2)), ["kp"], "assign.x")
    nested = "(" * limit + "kp" + ")" * limit
    assert expressions.evaluate(expressions.parse(nested, ["kp"], "assign.x"), {"kp": 2.0}, "assign.x") == 2.0
    with pytest.raises(ConfigError, match=f"nests {limit + 1} levels"):
        expressions.parse("(" + nested + ")", ["kp"], "assign.x")
    longest = "kp" + " " * (expressions.MAX_EXPRESSION_LENGTH - 2)
    assert expressions.evaluate(expressions.parse(longest, ["kp"], "assign.x"), {"kp": 3.0}, "assign.x") == 3.0
    with pytest.raises(ConfigError, match=f"has {expressions.MAX_EXPRESSION_LENGTH + 1} characters"):
        expressions.parse(longest + " ", ["kp"], "assign.x")
    assert math.isclose(expressions.evaluate(expressions.parse("-" * 99 + "kp", ["kp"], "w"), {"kp": 1.0}, "w"), -1.0)
