"""Shared fixtures: one closed-loop run per distinct (scenario, overrides), simulated once per test process and
read by every test that needs it."""

import pytest

from lomanip.config import load_scenario, resolve_scenario_path
from lomanip.overrides import apply_overrides
from lomanip.runner import run_scenario

_RUNS: dict = {}


def simulate(name: str, *sets: str, data: str | None = None):
    """(log, metrics) of scenario ``name`` (or the YAML text ``data``) with the ``--set`` overrides ``sets``;
    cached for the test process."""
    key = (name, sets, data)
    if key not in _RUNS:
        cfg = load_scenario(resolve_scenario_path(name)) if data is None else load_scenario(data=data)
        _RUNS[key] = run_scenario(apply_overrides(cfg, list(sets)))
    return _RUNS[key]


@pytest.fixture(scope="session")
def scenario_run():
    """``scenario_run(name, *sets, data=None)`` -> (log, metrics), each distinct run simulated once."""
    return simulate
