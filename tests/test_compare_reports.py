"""scripts/compare_reports.py: what moved between two report directories."""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from compare_reports import compare, main  # noqa: E402


def write(root: Path, label: str, **metrics):
    (root / label).mkdir(parents=True)
    (root / label / "metrics.json").write_text(json.dumps({"wall_time": 1.0, **metrics}))


def test_reports_moves_beyond_the_threshold_and_changed_falls(tmp_path, capsys):
    old, new = tmp_path / "old", tmp_path / "new"
    write(old, "a", fell=False, dcm_error_rms=0.010, tilt=1.0)
    write(new, "a", fell=False, dcm_error_rms=0.0101, tilt=1.5)  # +1 % (within 2 %), +50 %
    write(old, "b", fell=True, fall_time=24.8)
    write(new, "b", fell=False, fall_time=None)
    write(new, "only_new", fell=False)
    out = compare(old, new)
    assert out["a"] == ["tilt 1 -> 1.5 (+50 %)"]
    assert out["b"] == ["fell True -> False"]
    assert "only_new" not in out
    assert compare(old, new, threshold=0.5)["a"][0].startswith("dcm_error_rms")
    assert main([str(old), str(new)]) == 0
    assert "a: tilt" in capsys.readouterr().out
    assert main([str(old), str(tmp_path / "missing")]) == 2
