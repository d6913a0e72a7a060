"""No run's data is lost or mixed: a fall on the first tick still writes everything (exit 3), Ctrl-C keeps the log so
far (exit 130), a reused directory holds only the new run's files, a failed run leaves the old one as it was, and a
bad --out is refused before anything is simulated."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

import lomanip.runner
from lomanip.cli import main
from lomanip.logs import Log

RUN_FILES = {"log.npz", "config.yaml", "metrics.json"}


def _hidden(parent):
    return [p.name for p in parent.iterdir() if p.name.startswith(".")]


def test_a_fall_on_the_first_tick_writes_log_metrics_and_figures(tmp_path):
    out = tmp_path / "fell"
    assert main(["run", "stand", "--set", "sim.fall_height=0.9", "--out", str(out), "--quiet"]) == 3
    m = json.loads((out / "metrics.json").read_text())
    assert m["fell"] and m["fall_reason"] == "base height" and m["fall_time"] <= 0.002 and not m["interrupted"]
    log = Log.load(out)
    assert log.time.size >= 1 and log.time[0] == 0.0
    assert RUN_FILES | {"overview.png"} <= {p.name for p in out.iterdir()}
    assert _hidden(tmp_path) == []


def test_ctrl_c_stops_the_run_and_keeps_its_log(tmp_path):
    out = tmp_path / "stopped"
    proc = subprocess.Popen([sys.executable, "-m", "lomanip.cli", "run", "stand", "--out", str(out), "--no-plot"],
                            stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()  # 'stand: simulating 10.0 s' once the simulation has started (stderr is no tty)
    assert "simulating" in line, line
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    m = json.loads((out / "metrics.json").read_text())
    assert m["interrupted"] and not m["fell"] and 0.0 < m["sim_time"] < 9.0
    log = Log.load(out)
    assert log.time[-1] == pytest.approx(m["sim_time"], abs=0.01)
    assert {p.name for p in out.iterdir()} == RUN_FILES
    assert _hidden(tmp_path) == []


def test_a_reused_directory_holds_only_the_new_runs_files(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "stand", "--duration", "0.2", "--out", str(out), "--quiet"]) == 0
    assert "overview.png" in {p.name for p in out.iterdir()}
    assert main(["run", "stand", "--duration", "0.3", "--out", str(out), "--quiet", "--no-plot",
                 "--set", "st.k_p=1.5"]) == 0
    assert {p.name for p in out.iterdir()} == RUN_FILES  # no stale figure beside the new log
    assert "k_p: 1.5" in (out / "config.yaml").read_text()
    assert Log.load(out).time[-1] == pytest.approx(0.3, abs=1e-9)
    assert _hidden(tmp_path) == []


def test_an_existing_file_as_out_is_refused_before_simulating(tmp_path, monkeypatch, capfd):
    def no_build(*args, **kwargs):
        raise AssertionError("built a diagram for an output it cannot write")

    monkeypatch.setattr(lomanip.runner, "build_closed_loop", no_build)
    target = tmp_path / "results.txt"
    target.write_text("keep me\n")
    assert main(["run", "stand", "--out", str(target), "--quiet"]) == 2
    assert "exists and is not a directory" in capfd.readouterr().err
    assert target.read_text() == "keep me\n"


def test_a_run_that_fails_leaves_the_previous_run_as_it_was(tmp_path, monkeypatch, capfd):
    out = tmp_path / "run"
    assert main(["run", "stand", "--duration", "0.2", "--out", str(out), "--quiet", "--no-plot"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kwargs):
        raise RuntimeError("metrics broke")

    monkeypatch.setattr(lomanip.runner, "compute_metrics", broken)
    capfd.readouterr()
    assert main(["run", "stand", "--duration", "0.3", "--out", str(out), "--quiet", "--no-plot"]) == 1
    err = capfd.readouterr().err
    assert "internal error" in err and "metrics broke" in err
    os.unlink(err.strip().rsplit("the traceback is in ", 1)[1])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _hidden(tmp_path) == []


def test_a_plan_replaces_its_directory_whole(tmp_path):
    out = tmp_path / "plan"
    assert main(["plan", "plan_demo", "--duration", "0.5", "--out", str(out)]) == 0
    (out / "metrics.json").write_text("{}")  # left by something else: a previous output's file
    assert main(["plan", "plan_demo", "--duration", "0.6", "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"log.npz", "config.yaml", "plan.png"}
    assert os.listdir(tmp_path) == ["plan"]


def _dead_pid() -> int:
    """The pid of a process that has ended (and been reaped)."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_run_cleans_the_staging_its_killed_predecessors_left_and_no_live_ones(tmp_path):
    """Staged folders name their owner (.NAME.partial-PID-HOST-...): the next run into the same parent removes those
    of a process that is gone, of any target, and restores a previous output whose replacement was cut short; a live
    process's (this test's own pid) or another host's stays."""
    from lomanip.outputs import _host_tag

    host, dead = _host_tag(), _dead_pid()
    stale = [tmp_path / f".run.partial-{dead}-{host}-k1ll3d00", tmp_path / f".other.partial-{dead}-{host}-abcdefgh"]
    live = [tmp_path / f".run.partial-{os.getpid()}-{host}-l1ve0000", tmp_path / f".run.partial-{dead}-0badc0de-n0tm1ne0",
            tmp_path / ".run.partial-q8x1zz0a"]  # a live process's, another host's, one that names no owner
    for d in stale + live:
        d.mkdir()
        (d / "log.npz").write_bytes(b"half a log")
    # a kill between moving the previous output aside and putting the new one in place: the target is missing
    previous = tmp_path / f".kept.old-{dead}-{host}-0ld00000"
    (previous / "run").mkdir(parents=True)
    (previous / "run" / "config.yaml").write_text("the previous run\n")
    assert main(["run", "stand", "--duration", "0.1", "--out", str(tmp_path / "run"), "--quiet", "--no-plot"]) == 0
    assert {p.name for p in (tmp_path / "run").iterdir()} == RUN_FILES
    assert not any(d.exists() for d in stale + [previous])
    assert all((d / "log.npz").read_bytes() == b"half a log" for d in live)
    assert (tmp_path / "kept" / "config.yaml").read_text() == "the previous run\n"


def test_a_run_killed_while_writing_leaves_its_staging_and_the_next_run_removes_it(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "lomanip.cli", "run", "stand", "--duration", "0.2", "--quiet",
                             "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120.0
    staged = []
    while not staged and proc.poll() is None and time.monotonic() < deadline:
        staged = [p for p in tmp_path.iterdir() if p.name.startswith(".run.partial-")]
        time.sleep(0.002)
    assert staged, "the run ended before it staged its files"
    time.sleep(0.2)  # while its figures are drawn
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert staged[0].is_dir() and not out.exists()
    assert f".run.partial-{proc.pid}-" in staged[0].name
    assert main(["run", "stand", "--duration", "0.1", "--out", str(out), "--quiet", "--no-plot"]) == 0
    assert _hidden(tmp_path) == [] and {p.name for p in out.iterdir()} == RUN_FILES


def test_a_run_stopped_before_its_first_tick_writes_an_empty_log_and_its_outcome(tmp_path):
    """A Ctrl-C or SIGTERM as the simulation starts: no row yet, so the metrics are the outcome alone (it was a bug
    in the divergence check of the log)."""
    import threading

    from lomanip.resolve import load_resolved
    from lomanip.runner import run_scenario

    stop = threading.Event()
    stop.set()
    log, metrics = run_scenario(load_resolved("stand", [], 1.0), tmp_path / "run", stop=stop)
    assert log.time.size == 0
    assert metrics["interrupted"] is True and metrics["diverged"] is False and metrics["sim_time"] == 0.0
    assert json.loads((tmp_path / "run" / "metrics.json").read_text()) == metrics
