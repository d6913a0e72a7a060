"""Bad input through the command line: every case exits 2 with one line on stderr that names the field or the file,
prints no traceback, and creates or changes nothing on disk. An internal error says it is a bug and where its
traceback went (exit 1)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import importlib

import lomanip.cli
from cli_contract import CASE_FILES, assert_refused, snapshot, write_files
from lomanip.cli import main

STAND = ["run", "stand", "--quiet", "--no-plot"]
BAD_YAML = {
    "syntax.yaml": "duration: [1, 2\n",
    "list.yaml": "- a\n- b\n",
    "unknown.yaml": "description: x\nbogus: 1\n",
    "illtyped.yaml": "pg: {horizon: fast}\n",
    "scalar_for_list.yaml": "plan: {midpoint: 1}\n",
    "inf_duration.yaml": "duration: .inf\n",
    "nan_mass.yaml": "robot: {mass: .nan}\n",
    "kind.yaml": "plan: {footsteps: {kind: hop}}\n",
    "cart_one_waypoint.yaml": "object: {kind: cart, waypoints: [[0, 0, 0, 0]]}\n",
    "window.yaml": "analysis: {force_phases: [{name: a, start: 3, end: 2}]}\n",
    "time_step.yaml": "sim: {time_step: 0.0015}\n",
    "impedance.yaml": "hand_impedance: {mass: [1, 2, 3]}\n",
    "damping.yaml": "damping: {cop_admittance: 1}\n",
    "ik.yaml": "ik: {velocity_limit_scale: 0}\n",
    "qp.yaml": "qp: {friction: -1}\n",
    "st.yaml": "st: {k_p: .inf}\n",
    "step_limit.yaml": "description: x\nplan: {footsteps: {kind: list, steps: [{foot: left, x: 0.4, y: 0.105}]}}\n",
    "crossing.yaml": "description: x\nplan: {footsteps: {kind: list, steps: [{foot: left, x: 0.0, y: -0.2}]}}\n",
    "lift.yaml": ("description: x\nplan:\n"
                  "  left_hand: {contact: true, reference: {levels: [{time: 1, ramp: 1, force: [0, 0, 400]}]}}\n"
                  "  right_hand: {contact: true, reference: {levels: [{time: 1, ramp: 1, force: [0, 0, 400]}]}}\n"),
    "lift_disturbance.yaml": ("description: x\nplan:\n"
                              "  left_hand: {contact: true, disturbance: {levels: [{time: 1, force: [0, 0, 700]}]}}\n"),
    "load_body.yaml": "description: x\nsim: {loads: [{body: NOPE}]}\n",
    "empty.yaml": "",
    "comments_only.yaml": "# nothing but a comment\n",
    # a kilobyte that expands to 9^9 values through nested aliases ("billion laughs")
    "bomb.yaml": 'a: &a ["l", "l", "l", "l", "l", "l", "l", "l", "l"]\n' + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8)),
    "self_alias.yaml": "plan: &p {midpoint: *p}\n",
    "dup_key.yaml": "base: stand\nbase: walk\n",
    "dup_nested_key.yaml": "st: {k_p: 2.0, k_p: 3.0}\n",
    "deep_list.yaml": "duration: " + "[" * 5000 + "]" * 5000 + "\n",
    "deep_map.yaml": "plan: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n",
    "robot_layer.yaml": "robot_layer: {name: nosuch, period: 0.002, fields: [robot.mass]}\n",
    "million.yaml": ("scenario: stand\nvariants: [{name: a}, {name: b}, {name: c}, {name: d}, {name: e}, {name: f}, "
                     "{name: g}, {name: h}, {name: i}, {name: j}]\nrandom: {samples: 100000, parameters: "
                     "[{name: m, low: 50, high: 70}]}\nassign: {robot.mass: m}\n"),
    "grid_million.yaml": ("scenario: stand\nvariants: [{name: a}]\ngrid:\n" + "".join(
        f"  - {{name: p{i}, values: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}}\n" for i in range(6))
        + "assign: {robot.mass: p0 + p1 + p2 + p3 + p4 + p5}\n"),
}

# (id, argv, what the one line must name)
CASES = [
    # scenario files: syntax, types, ranges of every section, plan-time checks
    ("yaml-syntax", ["run", "y/syntax.yaml"], "y/syntax.yaml: YAML syntax error at line 2"),
    ("yaml-list", ["run", "y/list.yaml"], "must be a YAML mapping of fields"),
    ("yaml-unknown-field", ["run", "y/unknown.yaml"], "bogus: unknown field"),
    ("yaml-ill-typed", ["run", "y/illtyped.yaml"], "pg.horizon: expected a number, got 'fast'"),
    ("yaml-scalar-for-list", ["plan", "y/scalar_for_list.yaml"], "plan.midpoint: expected a list of numbers"),
    ("yaml-inf-duration", ["run", "y/inf_duration.yaml"], "duration: must be a finite number"),
    ("yaml-nan-mass", ["run", "y/nan_mass.yaml"], "robot.mass: must be a finite number"),
    ("yaml-footstep-kind", ["plan", "y/kind.yaml"], "plan.footsteps.kind: must be one of"),
    ("yaml-cart-waypoints", ["run", "y/cart_one_waypoint.yaml"], "object.waypoints: a cart needs at least 2"),
    ("yaml-analysis-window", ["run", "y/window.yaml"], "analysis.force_phases[0]: needs start < end"),
    ("yaml-sim-time-step", ["run", "y/time_step.yaml"], "sim.time_step: must divide controller.period"),
    ("yaml-hand-impedance", ["run", "y/impedance.yaml"], "hand_impedance.mass: must be a list of 6 numbers"),
    ("yaml-damping", ["run", "y/damping.yaml"], "damping.cop_admittance: must be a finite number in [0, 0.1]"),
    ("yaml-ik", ["run", "y/ik.yaml"], "ik.velocity_limit_scale"),
    ("yaml-qp", ["run", "y/qp.yaml"], "qp.friction"),
    ("yaml-st", ["run", "y/st.yaml"], "st.k_p: must be a finite number"),
    ("plan-step-limit", ["run", "y/step_limit.yaml"], "plan.footsteps.steps[0].x"),
    ("plan-crossing-feet", ["plan", "y/crossing.yaml"], "plan.footsteps.steps[0].y"),
    ("plan-kappa", ["run", "y/lift.yaml"], "plan.left_hand.reference, plan.right_hand.reference"),
    ("plan-kappa-disturbance", ["run", "y/lift_disturbance.yaml"], "plan.left_hand.disturbance"),
    ("plan-load-body", ["run", "y/load_body.yaml"], "sim.loads[0].body: no body 'NOPE'"),
    ("plan-cart-too-fast", ["run", "cart_pushing", "--set", "object.waypoints=[[2, 0.65, 0, 0], [3, 3, 0, 0]]"],
     "object.waypoints[1]: the cart moves too fast"),
    ("plan-walk-crossing", ["plan", "walk", "--set", "plan.footsteps.segments=[[0, -0.5, 0]]"],
     "plan.footsteps.segments[0]"),
    ("plan-grasp-reach", ["plan", "cart_pushing", "--set", "object.follow_distance=1.5"], "object.follow_distance"),
    ("yaml-missing", ["run", "y/nope.yaml"], "unknown scenario 'y/nope.yaml'"),
    ("yaml-directory", ["run", "y/dir.yaml"], "y/dir.yaml: not a file"),
    ("yaml-not-utf8", ["run", "y/binary.yaml"], "y/binary.yaml: cannot be read"),
    ("scenario-unknown", ["run", "nope"], "unknown scenario 'nope'"),
    ("yaml-empty", ["run", "y/empty.yaml"], "y/empty.yaml: is empty"),
    ("yaml-comments-only", ["plan", "y/comments_only.yaml"], "y/comments_only.yaml: is empty"),
    ("yaml-alias-bomb", ["run", "y/bomb.yaml"], "y/bomb.yaml: expands to"),
    ("yaml-alias-bomb-plan", ["plan", "y/bomb.yaml"], "at most 100000 values"),
    ("yaml-self-alias", ["run", "y/self_alias.yaml"], "y/self_alias.yaml: nests too deeply or refers to itself"),
    ("study-million-samples", ["sweep", "y/million.yaml", "--out", "study"], "the study has 1000000 runs"),
    ("study-million-grid", ["sweep", "y/grid_million.yaml", "--out", "study"], "10 x 10 x 10 x 10 x 10 x 10 points"),
    ("study-bomb", ["sweep", "y/bomb.yaml", "--out", "study"], "y/bomb.yaml: expands to"),
    # --set: one value, its field's type and range
    ("yaml-duplicate-key", ["run", "y/dup_key.yaml"], "y/dup_key.yaml: YAML syntax error at line 2, column 1: the key "
     "'base' is given twice"),
    ("yaml-duplicate-nested-key", ["plan", "y/dup_nested_key.yaml"], "the key 'k_p' is given twice"),
    ("yaml-deep-list", ["run", "y/deep_list.yaml"], "y/deep_list.yaml: nests too deeply"),
    ("yaml-deep-map", ["plan", "y/deep_map.yaml"], "y/deep_map.yaml: nests too deeply"),
    ("yaml-robot-layer-name", ["run", "y/robot_layer.yaml"], "robot_layer.name: the robot model a previous"),
    ("set-alias-bomb", [*STAND, "--set", "analysis.force_phases={a: &a [x,x,x,x,x,x,x,x,x], " + ", ".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]" for i in range(6)) + "}"],
     "not one YAML value (expands to"),
    ("set-deep", [*STAND, "--set", "plan.midpoint=" + "[" * 3000 + "]" * 3000], "not one YAML value (nests too deeply"),
    ("set-robot-layer", [*STAND, "--set", "robot_layer.name=nosuch"], "robot_layer is what resolving the scenario"),
    ("set-terrain-names", [*STAND, "--set", "floor.terrain=[{name: t, center: [0, 0], size: [1, 1]}, "
                                            "{name: t, center: [0, 0], size: [1, 1]}]"],
     "floor.terrain[1].name: must be a unique non-empty name"),
    ("set-inf-mass", [*STAND, "--set", "robot.mass=.inf"], "robot.mass: must be a finite number"),
    ("set-inf-friction", [*STAND, "--set", "sim.floor_friction=.inf"], "sim.floor_friction"),
    ("set-inf-step", [*STAND, "--set", "plan.footsteps.step_duration=.inf"], "plan.footsteps.step_duration"),
    ("set-scalar-for-list", ["plan", "plan_demo", "--set", "plan.midpoint=1"], "plan.midpoint: expected a list"),
    ("set-two-keys", [*STAND, "--set", "st.k_p=1.5, k_i: 7"], "st.k_p: expected a number"),
    ("set-rho-below-one", [*STAND, "--set", "st.zmp_lag_rho=0.5"], "st.zmp_lag_rho: must be 0 (the robot model's"),
    ("set-unknown-key", [*STAND, "--set", "pg.kapa=one"], "unknown key 'kapa' in pg"),
    ("set-dt-zero", [*STAND, "--set", "controller.period=0"], "controller.period: must be a finite number in [0.0005, 0.05] s"),
    ("set-contact", [*STAND, "--set", "sim.contact=soft"], "sim.contact: must be one of"),
    ("set-cart-model", [*STAND, "--set", "object.model=cart20"], "object.model: must name a model file"),
    ("set-object-kind", [*STAND, "--set", "object.kind=crate"], "object.kind: must be one of"),
    ("set-hand-frame", [*STAND, "--set", "plan.left_hand.frame=object"], "plan.left_hand.frame: 'object' needs an object"),
    ("set-model-path", [*STAND, "--set", "robot.name=../../etc/passwd"], "robot.name: must name a model file"),
    ("set-robot-not-a-robot", [*STAND, "--set", "robot.name=cart"], "robot.name: 'cart' is not a robot model"),
    ("set-no-equals", [*STAND, "--set", "controller.period"], "expected KEY=VALUE"),
    ("set-section", [*STAND, "--set", "st=3"], "--set st: is a section"),
    ("set-index", ["run", "cart_pushing", "--set", "floor.regions[9].friction=0.2"], "floor.regions has 3 entries"),
    ("set-integer", [*STAND, "--set", "plan.footsteps.num_steps=1.5"], "expected an integer"),
    ("set-fall-height", [*STAND, "--set", "sim.fall_height=0"], "sim.fall_height"),
    ("set-horizon", [*STAND, "--set", "pg.horizon=0.001"], "pg.horizon"),
    ("set-time-step", [*STAND, "--set", "sim.time_step=1e-6"], "sim.time_step"),
    ("set-ticks", [*STAND, "--set", "controller.period=0.0005", "--set", "sim.time_step=0.0005", "--duration", "200"],
     "controller ticks"),
    ("set-force-scale", [*STAND, "--set", "plan.hand_force_scale=-1"], "plan.hand_force_scale"),
    ("set-bool", [*STAND, "--set", "st.force_error_compensation=maybe"], "expected true or false"),
    ("set-yaml", [*STAND, "--set", "st.k_p=[1"], "not one YAML value"),
    ("duration-inf", [*STAND, "--duration", "inf"], "--duration inf: duration: must be a finite number"),
    ("duration-huge", [*STAND, "--duration", "1e9"], "--duration 1e+09: duration"),
    ("duration-negative", [*STAND, "--duration", "-1"], "duration: must be a finite number in (0, 600] s"),
    ("duration-text", [*STAND, "--duration", "abc"], "--duration: invalid float value: 'abc'"),
    ("command-unknown", ["frobnicate"], "invalid choice: 'frobnicate'"),
    ("command-missing-arg", ["run"], "the following arguments are required: scenario"),
    ("progress-and-quiet", ["run", "stand", "--progress", "--quiet"], "not allowed with argument"),
    # outputs
    ("out-existing-file", [*STAND, "--out", "afile.txt"], "--out afile.txt: exists and is not a directory"),
    ("out-other-directory", [*STAND, "--out", "notarun"], "--out notarun: a non-empty directory that is not"),
    ("out-under-file", [*STAND, "--out", "afile.txt/sub"], "afile.txt is a file"),
    ("plan-out-existing-file", ["plan", "plan_demo", "--out", "afile.txt"], "--out afile.txt: exists and is not"),
    ("diagram-out-file", ["diagram", "stand", "--out", "afile.txt"], "--out afile.txt: exists and is not a directory"),
    ("plan-out-a-run", ["plan", "plan_demo", "--out", "runs/ok"], "--out runs/ok: holds a run's output, which a plan"),
    ("run-out-a-plan", [*STAND, "--out", "runs/plan"], "--out runs/plan: holds a plan's output, which a run does not"),
    ("diagram-out-under-file", ["diagram", "stand", "--out", "afile.txt/sub"], "afile.txt is a file, not a directory"),
    ("diagram-depth", ["diagram", "stand", "--out", "dia", "--depth", "-1"], "--depth: must be in [0, 10]"),
    # a file system that refuses what its permissions allow (as root), or that is not writable (as anyone else)
    ("out-pseudo-file-system", [*STAND, "--out", "/proc/lomanip_run"], "--out /proc/lomanip_run: "),
    ("compare-out-pseudo-file-system", ["compare", "runs/ok", "runs/ok", "--out", "/proc/lomanip.png"],
     "--out /proc/lomanip.png: "),
    ("out-empty-run", [*STAND, "--out", ""], "--out: empty; give a path (or leave --out out for the default "
     "runs/stand)"),
    ("out-blank-run", [*STAND, "--out", "  "], "--out: empty"),
    ("out-empty-plan", ["plan", "plan_demo", "--out", ""], "default runs/plan_demo_plan"),
    ("out-empty-diagram", ["diagram", "stand", "--out", ""], "default runs/diagrams"),
    ("out-empty-compare", ["compare", "runs/ok", "runs/ok", "--out", ""], "--out: empty"),
    ("out-empty-sweep", ["sweep", "y/million.yaml", "--out", ""], "--out: empty"),
    ("out-empty-sweep-plot", ["sweep-plot", "runs/ok", "--out", ""], "--out: empty"),
    # plot and compare
    ("plot-missing", ["plot", "nowhere"], "nowhere: not a run directory (no such directory)"),
    ("plot-file", ["plot", "afile.txt"], "afile.txt: not a run directory"),
    ("plot-no-log", ["plot", "logs/empty"], "logs/empty/log.npz: no such log"),
    ("plot-truncated", ["plot", "logs/truncated"], "logs/truncated/log.npz: not a readable lomanip log"),
    ("plot-corrupt", ["plot", "logs/corrupt"], "logs/corrupt/log.npz: not a readable lomanip log"),
    ("plot-foreign", ["plot", "logs/foreign"], "logs/foreign/log.npz: not a lomanip log"),
    ("plot-narrowed-channel", ["plot", "logs/narrow"], "logs/narrow/log.npz: channel 'est.com' has 1 columns"),
    ("compare-narrowed-channel", ["compare", "runs/ok", "logs/narrow", "--out", "c.png"], "channel 'est.com' has 1"),
    ("compare-labels", ["compare", "runs/ok", "runs/ok", "--labels", "a"], "--labels: 1 labels for 2 runs"),
    ("compare-plan-log", ["compare", "runs/ok", "runs/plan", "--out", "c.png"], "runs/plan: lomanip compare needs"),
    ("compare-missing", ["compare", "runs/ok", "nowhere", "--out", "c.png"], "nowhere: no such log"),
    ("compare-out-dir", ["compare", "runs/ok", "runs/ok", "--out", "notarun"], "--out notarun: must end in"),
    ("compare-out-suffix", ["compare", "runs/ok", "runs/ok", "--out", "c.txt"], "--out c.txt: must end in one of"),
    ("compare-out-is-dir", ["compare", "runs/ok", "runs/ok", "--out", "adir.png"], "adir.png: exists and is not a file"),
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A directory with a short run, a plan, bad scenario files, bad logs and things that are not outputs."""
    root = tmp_path_factory.mktemp("cli")
    cwd = os.getcwd()
    os.chdir(root)
    try:
        assert main(["run", "stand", "--duration", "0.2", "--out", "runs/ok", "--quiet", "--no-plot"]) == 0
        assert main(["plan", "plan_demo", "--duration", "0.5", "--out", "runs/plan"]) == 0
    finally:
        os.chdir(cwd)
    write_files(root / "y", BAD_YAML)
    (root / "y" / "dir.yaml").mkdir()
    (root / "y" / "binary.yaml").write_bytes(b"duration: \xff\xfe\n")
    (root / "afile.txt").write_text("not a run\n")
    (root / "notarun").mkdir()
    (root / "notarun" / "notes.txt").write_text("mine\n")
    (root / "adir.png").mkdir()
    for name in ("empty", "truncated", "corrupt", "foreign"):
        (root / "logs" / name).mkdir(parents=True)
    good = (root / "runs" / "ok" / "log.npz").read_bytes()
    (root / "logs" / "truncated" / "log.npz").write_bytes(good[: len(good) // 2])
    (root / "logs" / "corrupt" / "log.npz").write_bytes(os.urandom(4096))
    np.savez(root / "logs" / "foreign" / "log.npz", a=np.zeros(3))
    (root / "logs" / "narrow").mkdir()
    with np.load(root / "runs" / "ok" / "log.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays["ch/est.com"] = arrays["ch/est.com"][:, :1]  # a file changed after it was written
    np.savez(root / "logs" / "narrow" / "log.npz", **arrays)
    return root


def test_what_no_one_should_wait_for_is_refused_at_once(workdir, monkeypatch, capfd):
    """A study of a million runs and a kilobyte alias bomb are refused in well under a second (they once expanded
    for hours)."""
    monkeypatch.chdir(workdir)
    for argv in (["sweep", "y/million.yaml", "--out", "study"], ["sweep", "y/grid_million.yaml", "--out", "study"],
                 ["run", "y/bomb.yaml"]):
        t0 = time.perf_counter()
        assert main(argv) == 2
        assert time.perf_counter() - t0 < 1.0, argv
    assert (workdir / "y" / "bomb.yaml").stat().st_size < 1024
    capfd.readouterr()


CASES_BEFORE_ISSUE_26 = 78  # the cases this file had when the campaign of issue 26 was filed


def test_there_are_enough_distinct_cases():
    """At least 50 distinct cases more than before issue 26, over this file and its siblings."""
    cases = []
    for name in CASE_FILES:
        try:
            cases += importlib.import_module(name).CASES
        except ModuleNotFoundError:
            continue
    assert len({c[0] for c in cases}) == len(cases)
    assert len({tuple(c[1]) for c in cases}) == len(cases)
    assert len(cases) >= CASES_BEFORE_ISSUE_26 + 50, len(cases)


@pytest.mark.parametrize("argv,names", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_exits_2_with_one_line_and_touches_nothing(workdir, argv, names, capfd):
    assert_refused(workdir, argv, names, capfd)


@pytest.mark.parametrize("argv,names", [
    (["run", "stand", "--set", "robot.mass=.inf"], "robot.mass"),
    (["plot", "logs/corrupt"], "logs/corrupt/log.npz"),
    (["run", "y/syntax.yaml"], "y/syntax.yaml"),
])
def test_the_installed_command_answers_in_one_line(workdir, argv, names):
    """The same contract from a new process (the console entry point), where nothing catches a traceback for us."""
    before = snapshot(workdir)
    proc = subprocess.run([sys.executable, "-m", "lomanip.cli", *argv], cwd=workdir, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lomanip: error: ") and names in lines[0], proc.stderr
    assert snapshot(workdir) == before


def test_an_internal_error_says_it_is_a_bug_and_keeps_the_traceback(monkeypatch, capfd):
    def broken(*args, **kwargs):
        raise RuntimeError("something inside broke")

    monkeypatch.setattr(lomanip.cli, "load_scenario", broken)  # what `lomanip list` loads each scenario with
    assert main(["list"]) == 1
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error (a bug" in err[0] and "something inside broke" in err[0], err
    path = Path(err[0].rsplit("the traceback is in ", 1)[1])
    try:
        text = path.read_text()
        assert "Traceback" in text and "something inside broke" in text
    finally:
        path.unlink()


# -------------------------------------------------------------------------------------------------- streams, signals
def _lomanip(*argv, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "lomanip.cli", *argv], **kwargs)


def test_a_closed_pipe_ends_quietly_with_141(tmp_path):
    """``lomanip list | head -1``: the reader goes away; lomanip drops the rest with the shell's code for SIGPIPE."""
    proc = _lomanip("list", cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before lomanip writes a line (it takes a second to start)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141, err
    assert err == "", err
    assert list(tmp_path.iterdir()) == []


def test_a_full_device_is_one_line_naming_stdout(tmp_path):
    with open("/dev/full", "w") as full:
        proc = _lomanip("list", cwd=tmp_path, stdout=full, stderr=subprocess.PIPE, text=True)
        err = proc.communicate(timeout=120)[1]
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert lines == ["lomanip: error: stdout: No space left on device"], err


def test_a_full_stderr_keeps_the_exit_code(tmp_path):
    """``2>/dev/full``: the error line cannot be written; the exit code still says bad input, and nothing else
    breaks."""
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "lomanip.cli", "run", "nope"], cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=full, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_a_closed_stderr_keeps_stdout_clean(tmp_path):
    """``2>&-``: the error line has nowhere to go, and it does not go to stdout."""
    proc = subprocess.run(f"exec 2>&-; exec {sys.executable} -m lomanip.cli run nope", shell=True, cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""


def test_a_ctrl_c_while_the_command_starts_is_one_line_and_130(tmp_path):
    """A Ctrl-C in the first second, while the command line's imports run (``python -m lomanip`` and the ``lomanip``
    script go through lomanip.entry): the code and the line of any other Ctrl-C, not Python's traceback."""
    proc = subprocess.Popen([sys.executable, "-m", "lomanip", "list"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(0.6)  # the interpreter is up and lomanip.entry listening; the imports take about a second more
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err == "lomanip: interrupted\n" and out == ""


def test_sigterm_stops_a_run_like_ctrl_c_with_143(tmp_path):
    """What a batch scheduler or ``timeout`` sends: the simulation stops, the log so far and its metrics are written
    (``interrupted``), and the exit code is 143."""
    out = tmp_path / "run"
    proc = _lomanip("run", "stand", "--duration", "60", "--out", str(out), "--no-plot", cwd=tmp_path,
                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()  # "stand: simulating 60.0 s": the loop is built and running
    assert "simulating" in first, first
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    stdout, rest = proc.communicate(timeout=120)
    assert proc.returncode == 143, first + rest
    assert "Traceback" not in first + rest + stdout
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True and 0.0 < metrics["sim_time"] < 60.0
    log = np.load(out / "log.npz")
    assert log["time"].size > 10 and abs(log["time"][-1] - metrics["sim_time"]) < 0.05
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no staged folder left
