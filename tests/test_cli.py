"""The command line: the planning demo writes a log and a figure; bad --set fails before any simulation."""

import numpy as np

from lomanip.cli import main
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
    assert "pg.kappa: must be 'model' or 'one'" in capsys.readouterr().err
    assert not (tmp_path / "log.npz").exists()
