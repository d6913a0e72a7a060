"""The schema of a study (``lomanip sweep SPEC.yaml``): a base scenario, the variants to compare, the parameters and
how they set config fields, the metrics to collect and the map to draw.

    description: "Cart pushing: true friction x cart mass"
    scenario: cart_pushing                # a name in diagrams/ or a path
    duration: 0.0                         # 0: the scenario's
    set: [object.expected.mass=10]        # --set assignments every run gets
    variants:
      - {name: full}
      - {name: no_compensation, set: [st.force_error_compensation=false]}
    grid:                                  # the full factorial of these values ...
      - {name: friction, values: [0.05, 0.2, 0.4, 0.6]}
      - {name: mass, values: [5, 20, 40, 62], unit: kg}
    random: {samples: 0, seed: 0, parameters: []}   # ... times random samples in [low, high] (seeded)
    assign:                                # config field <- an expression of the parameters
      object.actual.friction: friction
      object.actual.mass: mass
    metrics: [object_error_max, dcm_error_rms]
    plot: {x: friction, y: mass, metric: object_error_max}

An ``assign`` expression is arithmetic on the parameter names (+ - * / **, numbers, pi, and sin, cos, tan, radians,
degrees, sqrt, abs, min, max), or a list of such (for a vector field). Nothing here imports Drake or the domain
modules; ``lomanip.sweep`` expands a spec into runs and checks every run's config before anything runs.
"""

import math
import re
from dataclasses import dataclass, field

from lomanip.config.schema import ConfigError, Section, integer, num, numbers, require, sections

MAX_RUNS = 100_000  # runs in one study (points x variants): more would take hours to expand and days to run

IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass
class SweepParameterConfig(Section):
    """One axis of a study: its ``name`` (a column of the table, and what ``assign`` expressions use), the grid's
    ``values``, or for random samples the interval [``low``, ``high``]. ``ordered: false`` marks an axis without a
    "harder" end (a direction): the summary then gives no "stood up to" for it."""

    name: str = ""
    values: list[float] = numbers(-1.0e9, 1.0e9, max_items=1000)
    low: float = num(0.0, -1.0e9, 1.0e9)
    high: float = num(0.0, -1.0e9, 1.0e9)
    unit: str = ""
    ordered: bool = True

    def check(self, path: str) -> None:
        require(bool(IDENTIFIER.match(self.name)), f"{path}.name", "must be an identifier (letters, digits, _)",
                self.name)
        require(self.low <= self.high, f"{path}.high", f"must be >= low ({self.low:g})", self.high)


@dataclass
class SweepVariantConfig(Section):
    """A variant every parameter point runs with: its ``name`` and its ``--set`` assignments."""

    name: str = ""
    set: list[str] = field(default_factory=list)

    def check(self, path: str) -> None:
        require(bool(IDENTIFIER.match(self.name)), f"{path}.name", "must be an identifier (letters, digits, _)",
                self.name)


@dataclass
class SweepRandomConfig(Section):
    """``samples`` points drawn uniformly in the parameters' [low, high] with the generator seeded by ``seed``."""

    samples: int = integer(0, 0, 100_000)
    seed: int = integer(0, 0, 2**31 - 1)
    parameters: list[SweepParameterConfig] = sections(max_items=100)


@dataclass
class SweepPlotConfig(Section):
    """The map ``lomanip sweep-plot`` draws by default: parameters ``x`` and ``y`` (``y`` empty: a line over x) and
    the ``metric`` its colours show."""

    x: str = ""
    y: str = ""
    metric: str = ""


@dataclass
class SweepSpec(Section):
    description: str = ""
    scenario: str = ""
    duration: float = num(0.0, 0.0, 3600.0, "s")
    set: list[str] = field(default_factory=list)
    variants: list[SweepVariantConfig] = sections(max_items=100)
    grid: list[SweepParameterConfig] = sections(max_items=10)
    random: SweepRandomConfig = field(default_factory=SweepRandomConfig)
    assign: dict[str, str] = field(default_factory=dict)
    metrics: list[str] = field(default_factory=list)
    plot: SweepPlotConfig = field(default_factory=SweepPlotConfig)

    def parameter_names(self) -> list[str]:
        return [p.name for p in self.grid] + [p.name for p in self.random.parameters]

    def point_counts(self) -> list[int]:
        """The number of values of each grid parameter, then the random samples (if any): their product is the
        number of points."""
        return [len(p.values) for p in self.grid] + ([self.random.samples] if self.random.parameters else [])

    def num_runs(self) -> int:
        """Points x variants."""
        return math.prod(self.point_counts()) * len(self.variants)

    def _check_sets(self) -> None:
        """Each field is given once: by the study's ``set``, a variant's ``set`` (which may override the study's) or
        ``assign``; one given twice in one list, or by a variant and ``assign`` both, would be silently dropped."""
        def keys(items, where):
            out = {}
            for j, item in enumerate(items):
                key = item.split("=", 1)[0].strip()
                require(key not in out, f"{where}[{j}]", f"sets {key} again ({where}[{out.get(key)}] sets it)", item)
                out[key] = j
            return out

        assigned = set(self.assign)
        for key, j in keys(self.set, "set").items():
            require(key not in assigned, f"set[{j}]", f"sets {key}, which assign sets for every run", key)
        for i, v in enumerate(self.variants):
            for key, j in keys(v.set, f"variants[{i}].set").items():
                require(key not in assigned, f"variants[{i}].set[{j}]", f"sets {key}, which assign sets for every "
                        "run", key)

    def check(self, path: str) -> None:
        require(bool(self.scenario), "scenario", "must name a scenario (a name in diagrams/ or a YAML path)",
                self.scenario)
        require(bool(self.variants), "variants", "must list at least one variant ({name: ..., set: [...]})")
        seen = set()
        for i, v in enumerate(self.variants):
            require(v.name not in seen, f"variants[{i}].name", "must be unique", v.name)
            seen.add(v.name)
        names = self.parameter_names()
        require(bool(names), "grid", "a study needs parameters: grid entries (or random.parameters)")
        for i, p in enumerate(self.grid):
            require(bool(p.values), f"grid[{i}].values", "must list at least one value")
            require(len(set(p.values)) == len(p.values), f"grid[{i}].values", "must be distinct (a value twice "
                    "runs the same runs twice)", p.values)
            require(p.low == 0.0 and p.high == 0.0, f"grid[{i}]", "takes values, not low and high (the interval "
                    "of a random parameter)", [p.low, p.high])
        for i, p in enumerate(self.random.parameters):
            require(not p.values, f"random.parameters[{i}].values", "must be empty: a random parameter is drawn "
                    "in [low, high]", p.values)
        for i, f in enumerate(self.assign):
            require(f == f.strip() and " " not in f, f"assign[{i}]", "must be a field's dotted path, without spaces",
                    f)
        self._check_sets()
        if self.random.parameters:
            require(self.random.samples > 0, "random.samples", "must be > 0 when random.parameters are given",
                    self.random.samples)
        else:
            require(self.random.samples == 0, "random.parameters", "must list the sampled parameters when "
                    "random.samples > 0", self.random.samples)
        counts = self.point_counts()
        runs = self.num_runs()
        require(runs <= MAX_RUNS, "grid", f"the study has {runs} runs ({' x '.join(map(str, counts))} points x "
                f"{len(self.variants)} variants); at most {MAX_RUNS} (split it into several studies)")
        dupes = sorted({n for n in names if names.count(n) > 1})
        require(not dupes, "grid", "parameter names must be unique", dupes)
        reserved = {"run", "variant", "seed", "config_hash", "fell", "fall_time", "fall_reason", "error",
                    "wall_time"}
        clash = sorted(set(names) & reserved | {n for n in names if n in self.metrics})
        require(not clash, "grid", f"parameter names must differ from the table's own columns {sorted(reserved)} "
                "and from the metrics", clash)
        require(not set(self.metrics) & reserved, "metrics", f"must differ from the table's own columns "
                f"{sorted(reserved)}", sorted(set(self.metrics) & reserved))
        require(len(set(self.metrics)) == len(self.metrics), "metrics", "must be unique", self.metrics)
        require(bool(self.assign), "assign", "must map config fields to expressions of the parameters")
        if self.plot.x:
            require(self.plot.x in names, "plot.x", f"must be a parameter ({names})", self.plot.x)
        if self.plot.y:
            require(self.plot.y in names, "plot.y", f"must be a parameter ({names})", self.plot.y)
            require(self.plot.y != self.plot.x, "plot.y", "must differ from plot.x (leave it empty for a line over x)",
                    self.plot.y)
        if self.plot.metric:
            require(self.plot.metric in self.metrics, "plot.metric", f"must be one of metrics ({self.metrics})",
                    self.plot.metric)
