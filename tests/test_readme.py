"""The README's task examples are complete: each loads as it stands and runs in the closed loop; its study examples
load and expand into their runs."""

import re
from pathlib import Path

import pytest

from lomanip.config import load_scenario
from lomanip.runner import run_scenario
from lomanip.sweep.runs import expand, load_spec

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```yaml\n(.*?)```", README.read_text(), flags=re.S)
STUDIES = [b for b in BLOCKS if re.search(r"^variants:", b, flags=re.M)]
EXAMPLES = [b for b in BLOCKS if b not in STUDIES]


def test_the_readme_has_its_task_examples():
    assert len(EXAMPLES) >= 2


@pytest.mark.parametrize("text", EXAMPLES, ids=[f"example{i}" for i in range(len(EXAMPLES))])
def test_a_readme_example_loads_and_runs(text):
    cfg = load_scenario(data=text)
    cfg.duration = 2.0
    _, m = run_scenario(cfg)
    assert not m["fell"] and m["zmp_in_support_ratio"] >= 0.99


@pytest.mark.parametrize("text", STUDIES, ids=[f"study{i}" for i in range(len(STUDIES))])
def test_a_readme_study_loads_and_expands(tmp_path, text):
    path = tmp_path / "study.yaml"
    path.write_text(text)
    assert len(expand(load_spec(path), tmp_path)) >= 2
