"""A study expanded into its runs: every (parameter point, variant) with its resolved scenario config, seed and hash.

Expansion checks every run's config (the base scenario, the spec's and the variant's ``--set``s, the ``assign``ed
fields) before anything runs: a bad field is a ConfigError naming it, the variant and the parameter point.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lomanip.config.loading import load_typed
from lomanip.config.scenario import dump_scenario, load_scenario, resolve_scenario_path, validate
from lomanip.config.schema import ConfigError
from lomanip.config.sweep import SweepSpec
from lomanip.metrics import OBJECT_METRICS, PHASE_METRICS, RUN_METRICS
from lomanip.objects.registry import KINDS
from lomanip.overrides import apply_overrides
from lomanip.resolve import resolve, scenario_robot
from lomanip.robot.model import model_key
from lomanip.sweep import expressions


@dataclass(frozen=True)
class Run:
    """One task of a study: ``index`` (its row in the table), ``variant``, the parameter ``point`` (name -> value),
    ``seed``, the resolved scenario ``config`` (YAML) and ``config_hash`` (of the config, its robot model's data and the seed:
    what a rerun skips when the table already has it)."""

    index: int
    variant: str
    point: dict
    seed: int
    config: str
    config_hash: str

    def label(self) -> str:
        return f"{self.variant} " + " ".join(f"{k}={v:g}" for k, v in self.point.items())


def study_metrics() -> tuple[str, ...]:
    """The metrics a study may collect: the numbers lomanip.metrics and every object kind declare they put at the
    top level of a run's metrics.json (a run that lacks one, with no object or a window it did not reach, leaves it
    NaN)."""
    kinds = tuple(name for cls in KINDS.values() for name in cls.metric_names)
    return RUN_METRICS + PHASE_METRICS + OBJECT_METRICS + kinds


def load_spec(path: str | Path) -> SweepSpec:
    """A study spec file, validated (ConfigError naming the file and the field); a metric no run reports is refused
    before anything runs (it would be an empty column)."""
    spec = load_typed(SweepSpec, path)
    known = study_metrics()
    for i, m in enumerate(spec.metrics):
        close = difflib.get_close_matches(m, known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        if m not in known:
            raise ConfigError(f"{path}: metrics[{i}]: must be a metric of a run's metrics.json{hint}, one of "
                              f"{sorted(known)}, got {m!r}")
    return spec


def config_hash(config: str, seed: int) -> str:
    return hashlib.sha256(f"{config}\nseed: {seed}\n".encode()).hexdigest()[:16]


def _points(spec: SweepSpec) -> list[dict]:
    """The grid's full factorial, times the random samples (uniform in [low, high], drawn with random.seed) when
    there are random parameters."""
    names = [p.name for p in spec.grid]
    grid = [dict(zip(names, combo)) for combo in itertools.product(*(p.values for p in spec.grid))]
    params = spec.random.parameters
    if not params:
        return grid
    rng = np.random.default_rng(spec.random.seed)
    draws = rng.uniform([p.low for p in params], [p.high for p in params], (spec.random.samples, len(params)))
    samples = [{p.name: float(v) for p, v in zip(params, row)} for row in draws]
    return [{**g, **r} for g in grid for r in samples]


def _value_text(value) -> str:
    """A --set value: a float as repr gives it (exact), a list as a YAML flow list."""
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    return repr(float(value))


PROGRESS_PERIOD = 5.0  # s between expand's progress calls (each run's config is checked: about 10 ms a run)


def expand(spec: SweepSpec, spec_dir: str | Path | None = None, progress=None) -> list[Run]:
    """The runs of ``spec``, point-major (every variant of a point, then the next point). A relative scenario path
    is taken from ``spec_dir`` (the spec file's folder) when the file is there. ``progress(done, total)`` is called
    every PROGRESS_PERIOD seconds while the runs are checked (a large study takes minutes)."""
    scenario = spec.scenario
    if spec_dir is not None and scenario.endswith((".yaml", ".yml")) and (Path(spec_dir) / scenario).is_file():
        scenario = str(Path(spec_dir) / scenario)
    base = load_scenario(resolve_scenario_path(scenario))
    names = spec.parameter_names()
    trees = {f: expressions.parse(text, names, f"assign.{f}") for f, text in spec.assign.items()}
    used = set().union(*(expressions.names_used(t) for t in trees.values()))
    unused = [n for n in names if n not in used]
    if unused:
        raise ConfigError(f"assign: the parameters {unused} set no config field (use them in an assign expression)")
    runs = []
    total = spec.num_runs() if progress is not None else 0
    next_note = time.monotonic() + PROGRESS_PERIOD
    for point in _points(spec):
        if progress is not None and time.monotonic() >= next_note:
            progress(len(runs), total)
            next_note = time.monotonic() + PROGRESS_PERIOD
        assigned = [f"{f}={_value_text(expressions.evaluate(t, point, f'assign.{f}'))}" for f, t in trees.items()]
        for variant in spec.variants:
            index = len(runs)
            where = f"variant {variant.name} at " + ", ".join(f"{k}={v:g}" for k, v in point.items())
            try:
                cfg = apply_overrides(base, list(spec.set) + list(variant.set) + assigned)
                if spec.duration > 0.0:
                    cfg.duration = spec.duration
                    validate(cfg)
                cfg = resolve(cfg)  # the robot's values in the config and its hash, and checked now
            except ConfigError as e:
                raise ConfigError(f"{where}: {e}") from e
            # the hash also covers the robot model (its gains, posture seed, ZMP lag table): edit it and the runs redo
            config = dump_scenario(cfg)
            robot_data = model_key(scenario_robot(cfg))
            # the study's seed: a run's hash depends on its config alone, so editing the spec (a grid value, a
            # variant) keeps every unchanged run's row
            seed = spec.random.seed
            runs.append(Run(index, variant.name, dict(point), seed, config, config_hash(config + robot_data, seed)))
    return runs
