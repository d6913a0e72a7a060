"""The command line: the planning demo writes a log and a figure; bad --set fails before any simulation."""

import numpy as np

import lomanip.cli
import lomanip.runner
from lomanip.cli import main
from lomanip.config import load_scenario
from lomanip.logs import Log


def test_plan_demo_writes_log_and_png(tmp_path):
    assert main(["plan", "plan_demo", "--out", str(tmp_path), "--duration", "3"]) == 0
    png = tmp_path / "plan.png"
    assert png.stat().st_size > 20_000
    log = Log.load(tmp_path)
    assert log.time[-1] >= 3.0 - 1e-9
    assert np.isfinite(log["pg.com"]).all()
    assert "pg.kappa" in log and log.meta["kind"] == "planner"


def test_bad_set_fails_with_the_key(tmp_path, capsys):
    assert main(["plan", "plan_demo", "--out", str(tmp_path), "--set", "pg.kappa=2"]) == 2
    assert "pg.kappa: must be one of ['model', 'one']" in capsys.readouterr().err
    assert not (tmp_path / "log.npz").exists()


def test_run_then_plot_compare_and_diagram_from_saved_logs(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    # the PG told nothing of the 30 N per hand ramp: all of it is force error (a planned load the hands follow is none)
    blind = ["--set", "pg.hand_wrenches=ignore"]
    assert main(["run", "test_case_3", "--out", str(a), "--duration", "2.5", "--quiet", *blind]) == 0
    assert main(["run", "test_case_3", "--out", str(b), "--duration", "2.5", "--quiet", "--no-plot", *blind,
                 "--set", "st.force_error_compensation=false"]) == 0
    for d in (a, b):
        assert (d / "metrics.json").stat().st_size > 100 and (d / "config.yaml").exists()
    # the resolved configs say what ran, and the switch took effect: without compensation the ST's CoM target is
    # the PG's CoM (no CoM strategy shift); with it, it is shifted by gamma_bar_L
    assert load_scenario(a / "config.yaml").st.force_error_compensation
    assert not load_scenario(b / "config.yaml").st.force_error_compensation
    log_a, log_b = Log.load(a / "log.npz"), Log.load(b / "log.npz")
    np.testing.assert_allclose(log_b["st.com_target"][:, :2], log_b["pg.com"][:, :2], atol=1e-12)
    np.testing.assert_allclose(log_a["st.com_target"][:, :2], log_a["pg.com"][:, :2] - log_a["st.gamma_error_low"],
                               atol=1e-12)
    assert np.abs(log_a["st.gamma_error_low"]).max() > 1e-4  # the unplanned ramp did give a gamma error
    assert (a / "overview.png").exists() and not (b / "overview.png").exists()  # run plots unless --no-plot
    (a / "overview.png").unlink()

    def no_simulation(*args, **kwargs):
        raise AssertionError("plotting must not simulate")

    for module in (lomanip.cli, lomanip.runner):  # where a simulation would be built
        monkeypatch.setattr(module, "build_closed_loop", no_simulation)
    assert main(["plot", str(a)]) == 0
    for name in ("overview.png", "gamma_split.png"):
        assert (a / name).stat().st_size > 20_000
    out = tmp_path / "cmp.png"
    assert main(["compare", str(a), str(b), "--labels", "on,off", "--out", str(out)]) == 0
    assert out.stat().st_size > 20_000
    monkeypatch.undo()
    assert main(["diagram", "stand", "--out", str(tmp_path / "dia")]) == 0
    dot = (tmp_path / "dia" / "stand.dot").read_text()
    for block in ("ref", "pg", "est", "st", "qp", "damping", "ik", "ft", "contact", "servo"):  # Fig. 1, by name
        assert f"name={block}\n" in dot, block
    assert "Demultiplexer" not in dot  # each block's bundle slices are inside it: every drawn wire has a name


def test_list_names_every_scenario(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("stand", "step_in_place", "walk", "test_case_1", "test_case_2", "test_case_3", "plan_demo", "cart_pushing",
                 "cart_pushing_turn", "cart_pushing_high_friction", "cart_pushing_friction_change",
                 "cart_pushing_sticky_region"):
        assert name in out
