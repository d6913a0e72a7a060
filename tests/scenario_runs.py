"""Run a scenario (with overrides) once per test module and keep its log and metrics."""

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.overrides import apply_overrides
from lomanip.runner import run_scenario


def run(name: str, *sets: str, out=None):
    cfg = apply_overrides(load_scenario(resolve_scenario_path(name)), list(sets))
    return run_scenario(cfg, out)
