"""lomanip sweep: specs checked up front, one table whatever the scheduler, resume, failing runs, maps."""

import fcntl
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("distributed")

from distributed import Client  # noqa: E402

from lomanip.cli import main, resolve_sweep_spec  # noqa: E402
from lomanip.config.schema import ConfigError  # noqa: E402
from lomanip.sweep.engine import run_sweep  # noqa: E402
from lomanip.sweep.plots import plot_sweep, stands_up_to, summary_lines  # noqa: E402
from lomanip.sweep.runs import expand, load_spec  # noqa: E402
from lomanip.sweep.table import finished_rows  # noqa: E402

TINY = """
description: "tiny: two gains x two variants, 1 s of standing"
scenario: stand
duration: 1.0
variants:
  - {name: full}
  - {name: no_compensation, set: [st.force_error_compensation=false]}
grid:
  - {name: kp, values: [1.0, 1.5]}
assign:
  st.k_p: kp
metrics: [dcm_error_rms, max_base_tilt_deg]
plot: {x: kp, metric: dcm_error_rms}
"""


def write_spec(tmp_path: Path, text: str, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def measured(frame):
    """The table without its one measurement column."""
    return frame.drop(columns="wall_time").reset_index(drop=True)


@pytest.fixture(scope="module")
def synchronous(tmp_path_factory):
    """The tiny study with Dask's synchronous scheduler: the reference table."""
    tmp = tmp_path_factory.mktemp("sync")
    spec = write_spec(tmp, TINY)
    return spec, run_sweep(spec, tmp / "out", scheduler="synchronous", echo=lambda s: None)


# ------------------------------------------------------------------------------------------------ the spec
@pytest.mark.parametrize("edit, message", [
    (("st.k_p: kp", "st.no_such_gain: kp"), "variant full at kp=1: --set st.no_such_gain"),
    (("st.k_p: kp", "st.k_p: kp * 100"), "variant full at kp=1: --set st.k_p=100.0: st.k_p: must be"),
    (("st.k_p: kp", "st.k_p: kq"), "assign.st.k_p: 'kq' uses 'kq', not a parameter"),
    (("st.k_p: kp", "st.k_p: __import__('os')"), "assign.st.k_p"),
    (("st.k_p: kp", "st.k_p: '1.2'"), "the parameters ['kp'] set no config field"),
    (("{name: no_compensation,", "{name: full,"), "variants[1].name: must be unique"),
    (("{name: kp,", "{name: fell,"), "parameter names must differ from the table's own columns"),
    (("scenario: stand", "scenario: nowhere"), "unknown scenario 'nowhere'"),
    (("duration: 1.0", "duration: -1.0"), "duration: must be a finite number in [0, 3600] s"),
    (("st.k_p: kp", "st.k_p: (-kp) ** 0.5"), "not a finite real number"),
    (("st.k_p: kp", "st.k_p: kp * sin"), "names the function 'sin' without calling it"),
    (("metrics: [dcm_error_rms", "metrics: [fall_time"), "metrics: must differ from the table's own columns"),
    (("metrics: [dcm_error_rms, max_base_tilt_deg]", "metrics: [dcm_error_rms, dcm_error_rms]"),
     "metrics: must be unique"),
    (("metrics: [dcm_error_rms", "metrics: [no_such_metric, dcm_error_rms"), "metrics[0]: must be a metric of a run's metrics.json"),
    (("plot: {x: kp,", "plot: {x: kp, y: kp,"), "plot.y: must differ from plot.x"),
    (("st.k_p: kp", "st.k_p: '" + "(" * 300 + "kp" + ")" * 300 + "'"), "nests 300 levels"),
])
def test_a_bad_spec_is_one_error_naming_the_field_before_anything_runs(tmp_path, edit, message):
    spec = write_spec(tmp_path, TINY.replace(*edit))
    with pytest.raises(ConfigError, match=None) as e:
        expand(load_spec(spec), tmp_path)
    assert message in str(e.value)


def test_expansion_is_point_major_with_the_fields_assigned(tmp_path):
    runs = expand(load_spec(write_spec(tmp_path, TINY)), tmp_path)
    assert [(r.index, r.variant, r.point["kp"]) for r in runs] == [
        (0, "full", 1.0), (1, "no_compensation", 1.0), (2, "full", 1.5), (3, "no_compensation", 1.5)]
    assert "k_p: 1.5" in runs[2].config and "force_error_compensation: false" in runs[3].config
    assert len({r.config_hash for r in runs}) == 4


def test_expanding_a_study_says_how_far_it_has_checked(tmp_path, monkeypatch):
    """A large study's runs take minutes to check (about 10 ms a run): ``progress(done, total)`` says how far."""
    import lomanip.sweep.runs as runs_module

    monkeypatch.setattr(runs_module, "PROGRESS_PERIOD", 0.0)
    calls = []
    spec = load_spec(write_spec(tmp_path, TINY))
    runs = expand(spec, tmp_path, progress=lambda done, total: calls.append((done, total)))
    assert spec.num_runs() == len(runs) == 4
    assert calls == [(0, 4), (2, 4)]  # before each point (two variants each)


def test_expressions_set_vector_fields(tmp_path):
    text = TINY.replace("st.k_p: kp", "plan.midpoint: '[kp * cos(radians(90.0)), kp, 0.0]'")
    runs = expand(load_spec(write_spec(tmp_path, text)), tmp_path)
    assert "midpoint: [9.184850993605148e-17, 1.5, 0.0]" in runs[2].config  # 1.5 cos(pi / 2), 1.5, 0


# ------------------------------------------------------------------------------------------------ running
@pytest.mark.slow
def test_one_table_with_the_synchronous_scheduler_a_local_cluster_and_a_real_scheduler(tmp_path, synchronous):
    """The tiny study three ways: Dask's synchronous scheduler, a 2-worker LocalCluster, and a scheduler and two
    worker processes started here on 127.0.0.1 from Dask's command lines. The tables are identical (but for the
    wall times)."""
    spec, ref = synchronous
    assert ref.ran == 4 and not ref.interrupted
    assert list(ref.table["fell"]) == [False] * 4 and (ref.table["error"] == "").all()
    assert (np.diff(ref.table["dcm_error_rms"].to_numpy()[[0, 2]]) < 0).all()  # a stiffer k_p, a smaller error

    local = run_sweep(spec, tmp_path / "local", workers=2, echo=lambda s: None)
    pd.testing.assert_frame_equal(measured(local.table), measured(ref.table))

    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    assert dask, "the dask command line comes with dask[distributed]"
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sched_file)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if sched_file.is_file() and sched_file.stat().st_size > 0:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                           "--host", "127.0.0.1"], env=env, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL))

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        remote = run_sweep(spec, tmp_path / "remote", scheduler=address, echo=lambda s: None)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    pd.testing.assert_frame_equal(measured(remote.table), measured(ref.table))
    # the file a user opens is the table
    pd.testing.assert_frame_equal(measured(pd.read_parquet(remote.path)), measured(ref.table))


@pytest.mark.slow
def test_an_interrupted_sweep_keeps_its_runs_and_a_rerun_runs_only_the_rest(tmp_path, synchronous):
    spec, ref = synchronous
    out = tmp_path / "out"
    stop = threading.Event()
    first = run_sweep(spec, out, scheduler="synchronous", stop=stop, echo=lambda s: None,
                      on_row=lambda run, row: stop.set() if run.index == 1 else None)
    assert first.interrupted and first.ran == 2 and len(first.table) == 2
    pd.testing.assert_frame_equal(measured(first.table), measured(ref.table.iloc[:2]))
    kept = {f.name: f.stat().st_mtime_ns for f in (out / "rows").iterdir()}
    ran = []
    second = run_sweep(spec, out, scheduler="synchronous", echo=lambda s: None,
                       on_row=lambda run, row: ran.append(run.index))
    assert (second.ran, second.skipped, ran) == (2, 2, [2, 3])  # the finished runs are not run again
    assert all((out / "rows" / name).stat().st_mtime_ns == t for name, t in kept.items())
    pd.testing.assert_frame_equal(measured(second.table), measured(ref.table))
    assert len(finished_rows(out)) == 4


@pytest.mark.slow
def test_a_run_that_raises_is_a_row_with_its_error_and_the_sweep_finishes(tmp_path):
    """A variant whose plan cannot be followed (its hand pulls the robot up by more than its weight: kappa < 0,
    eq. 3d) passes the config checks and raises inside its run: its row holds the error, the others ran."""
    text = TINY.replace("  - {name: no_compensation, set: [st.force_error_compensation=false]}",
                        "  - {name: lifted, set: [plan.left_hand.contact=true, 'plan.left_hand.reference.levels="
                        "[{time: 0.0, ramp: 0.0, force: [0.0, 0.0, 700.0]}]']}")
    result = run_sweep(write_spec(tmp_path, text), tmp_path / "out", scheduler="synchronous", echo=lambda s: None)
    t = result.table
    assert len(t) == 4 and result.ran == 4
    lifted = t[t["variant"] == "lifted"]
    assert lifted["error"].str.contains("kappa").all() and lifted["fell"].isna().all()
    assert lifted["dcm_error_rms"].isna().all()
    full = t[t["variant"] == "full"]
    assert (full["error"] == "").all() and (~full["fell"].astype(bool)).all()
    lines = summary_lines(t, x="kp", y="kp")
    assert lines[1] == "lifted: all 2 runs raised (see the table's error column)"
    assert plot_sweep(tmp_path / "out").is_file()  # the maps draw around the runs that raised


@pytest.mark.slow
def test_a_metric_a_run_does_not_have_is_an_empty_column_not_an_abort(tmp_path):
    text = TINY.replace("  - {name: no_compensation, set: [st.force_error_compensation=false]}\n", "").replace(
        "metrics: [dcm_error_rms, max_base_tilt_deg]", "metrics: [dcm_error_rms, object_final_error_m]").replace(
        "plot: {x: kp, metric: dcm_error_rms}", "")  # a metric of a run with an object; this one has none
    said = []
    result = run_sweep(write_spec(tmp_path, text), tmp_path / "out", scheduler="synchronous", echo=said.append)
    assert result.ran == 2 and (result.table["error"] == "").all()
    assert result.table["object_final_error_m"].isna().all() and result.table["dcm_error_rms"].notna().all()
    assert any("metric 'object_final_error_m' is in no finished run" in line for line in said)


def test_a_folder_another_sweep_writes_to_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ConfigError, match="another sweep is writing there"):
            run_sweep(write_spec(tmp_path, TINY), out, scheduler="synchronous", echo=lambda s: None)
    assert not (out / "rows").exists()


def test_a_grid_times_random_samples_keeps_unchanged_runs_hashes(tmp_path):
    text = TINY.replace("assign:", "random: {samples: 3, seed: 7, parameters: [{name: w, low: 0.0, high: 0.1}]}\n"
                                   "assign:\n  plan.midpoint[0]: w")
    runs = expand(load_spec(write_spec(tmp_path, text)), tmp_path)
    assert len(runs) == 2 * 3 * 2 and len({r.point["w"] for r in runs}) == 3
    assert all(0.0 <= r.point["w"] <= 0.1 for r in runs) and {r.seed for r in runs} == {7}
    # a new grid value leaves the other runs' hashes as they were (the hash is of the config and the study's seed)
    more = expand(load_spec(write_spec(tmp_path, text.replace("values: [1.0, 1.5]", "values: [1.0, 1.25, 1.5]"),
                                       "more.yaml")), tmp_path)
    assert {r.config_hash for r in runs} <= {r.config_hash for r in more}


# ------------------------------------------------------------------------------------------------ maps
def _frame(fell: dict) -> "pd.DataFrame":
    rows = []
    for i, ((a, b), f) in enumerate(fell.items()):
        rows.append({"run": i, "variant": "v", "a": a, "b": b, "seed": i, "config_hash": str(i), "fell": f,
                     "fall_time": np.nan, "fall_reason": "", "error": "", "m": float(a + b), "wall_time": 1.0})
    return pd.DataFrame(rows)


def test_the_envelope_summary_is_the_largest_value_up_to_which_every_run_stood():
    fell = {(a, b): a + b > 3 for a in (0, 1, 2, 3) for b in (0, 1, 2)}
    frame = _frame(fell)
    assert stands_up_to(frame, "a") == 1.0  # a = 2 falls with b = 2
    assert stands_up_to(frame, "b") == 0.0  # b = 1 falls with a = 3
    assert summary_lines(frame) == ["v: stood in 9 of 12 runs (75 %); every run stood up to a <= 1, b <= 0"]
    assert stands_up_to(_frame({(0, 0): True, (1, 0): False}), "a") is None
    assert summary_lines(frame, x="a", y="b")[0].endswith("the largest b it stood at, by a: 0: 2, 1: 2, 2: 1, 3: 0")
    # an axis without a harder end (a direction) gets no "up to"
    assert summary_lines(frame, unordered=("b",)) == ["v: stood in 9 of 12 runs (75 %); every run stood up to a <= 1"]


@pytest.mark.slow
def test_sweep_command_runs_resumes_and_draws_from_the_table(tmp_path, synchronous, capsys):
    spec, ref = synchronous
    out = tmp_path / "out"
    shutil.copytree(Path(ref.path).parent, out)  # a finished study: the command only reads and draws it
    assert main(["sweep", str(spec), "--out", str(out), "--scheduler", "synchronous"]) == 0
    text = capsys.readouterr().out
    assert "4 runs (0 run now, 4 already there)" in text and "full: stood in 2 of 2 runs (100 %)" in text
    assert (out / "sweep.png").stat().st_size > 10_000
    assert main(["sweep-plot", str(out), "--metric", "max_base_tilt_deg", "--out", str(tmp_path / "m.png")]) == 0
    assert (tmp_path / "m.png").is_file()
    assert plot_sweep(out) == out / "sweep.png"


def test_sweep_command_errors_are_one_line(tmp_path, capsys):
    spec = write_spec(tmp_path, TINY.replace("st.k_p: kp", "st.k_p: kp * 100"))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "st.k_p: must be" in err
    assert main(["sweep", "no_such_study"]) == 2
    assert "unknown study 'no_such_study'" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--workers", "0"]) == 2
    assert main(["sweep-plot", str(tmp_path)]) == 2
    assert "no results.parquet" in capsys.readouterr().err


def test_the_shipped_studies_expand(tmp_path):
    sizes = {}
    for name in ("cart_friction_mass", "test_case_3_disturbance", "push_recovery"):
        path = resolve_sweep_spec(name)
        sizes[name] = len(expand(load_spec(path), path.parent))
    assert sizes == {"cart_friction_mass": 48, "test_case_3_disturbance": 40, "push_recovery": 48}
