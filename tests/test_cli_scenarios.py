"""Every shipped scenario works with every command (run, plan, plot, diagram, compare), on short durations."""

import json

import pytest

from lomanip.cli import main
from lomanip.config import DIAGRAMS_DIR
from lomanip.logs import Log

SCENARIOS = sorted(p.stem for p in DIAGRAMS_DIR.glob("*.yaml"))


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_command_on(name, tmp_path, capfd):
    run, plan = tmp_path / "run", tmp_path / "plan"
    assert main(["run", name, "--duration", "0.3", "--out", str(run), "--quiet"]) == 0, capfd.readouterr().err
    m = json.loads((run / "metrics.json").read_text())
    assert not m["fell"] and not m["interrupted"] and m["sim_time"] == pytest.approx(0.3)
    assert (run / "overview.png").stat().st_size > 10_000
    assert main(["plan", name, "--duration", "0.3", "--out", str(plan)]) == 0, capfd.readouterr().err
    assert Log.load(plan).meta["kind"] == "planner" and (plan / "plan.png").exists()
    for png in run.glob("*.png"):
        png.unlink()
    assert main(["plot", str(run)]) == 0 and (run / "overview.png").exists()
    assert main(["plot", str(plan)]) == 0
    out = tmp_path / "compare.png"
    assert main(["compare", str(run), str(run), "--labels", "a,b", "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000
    assert main(["diagram", name, "--out", str(tmp_path / "dia")]) == 0
    assert "zmp_command" in (tmp_path / "dia" / f"{name}.dot").read_text()  # named wires
