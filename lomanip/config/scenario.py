"""A scenario: the top-level schema of diagrams/*.yaml, its cross-section rules, and loading, dumping and naming.

Files are loaded with ``pydrake.common.yaml.yaml_load_typed`` (an unknown or ill-typed field is an error), then every
section validates itself (``Section.validate``); every failure is a ``ConfigError`` naming the file and the field.
"""


from dataclasses import dataclass, field
from pathlib import Path

from lomanip.config.controller import (FootDampingConfig, HandImpedanceConfig, IkConfig, PgConfig, StConfig,
                                           WrenchQpConfig)
from lomanip.config.models import RobotConfig
from lomanip.config.objects import CartConfig
from lomanip.config.paths import DIAGRAMS_DIR, MODELS_DIR
from lomanip.config.plan import T_MAX, PlanConfig
from lomanip.config.schema import ConfigError, Section, num, require, section_data, sections
from lomanip.config.sim import SimConfig

DURATION_MAX = 600.0  # s of simulated time
# the log and the reference plan hold about 2 kB per controller tick, the hand loads 50 B per plant step per body
MAX_TICKS = 300_000
MAX_PLANT_STEPS = 3_000_000


@dataclass
class WindowConfig(Section):
    """A time window of a run for the analysis in metrics.json; ``period`` for windows of a periodic disturbance."""

    name: str = ""
    start: float = num(0.0, 0.0, T_MAX, "s")
    end: float = num(0.0, 0.0, T_MAX, "s")
    period: float = num(0.0, 0.0, T_MAX, "s")

    def check(self, path: str) -> None:
        require(self.start < self.end, path, "needs start < end (the window is clipped to the run)",
                [self.start, self.end])


@dataclass
class AnalysisConfig(Section):
    """Windows the scenario's metrics are computed over: ``force_phases`` (steady hand force: ZMP deviation, CoM offset,
    lateral sway per phase) and ``disturbance_windows`` (one per period of test case 3's sinusoids)."""

    force_phases: list[WindowConfig] = sections(max_items=100)
    disturbance_windows: list[WindowConfig] = sections(max_items=100)


@dataclass
class ScenarioConfig(Section):
    description: str = ""
    duration: float = num(10.0, 0.0, DURATION_MAX, "s", lo_open=True)
    robot: RobotConfig = field(default_factory=RobotConfig)
    plan: PlanConfig = field(default_factory=PlanConfig)
    pg: PgConfig = field(default_factory=PgConfig)
    st: StConfig = field(default_factory=StConfig)
    qp: WrenchQpConfig = field(default_factory=WrenchQpConfig)
    damping: FootDampingConfig = field(default_factory=FootDampingConfig)
    ik: IkConfig = field(default_factory=IkConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    analysis: AnalysisConfig = field(default_factory=AnalysisConfig)
    cart: CartConfig = field(default_factory=CartConfig)
    hand_impedance: HandImpedanceConfig = field(default_factory=HandImpedanceConfig)

    def check(self, path: str) -> None:
        dt, h = self.pg.dt, self.sim.time_step
        require(h <= dt + 1e-15, "sim.time_step", f"must be <= pg.dt = {dt:g} s", h)
        ratio = dt / h
        require(abs(ratio - round(ratio)) < 1e-9, "sim.time_step", f"must divide pg.dt = {dt:g} s", h)
        require(self.duration / dt <= MAX_TICKS, "duration",
                f"must be <= {MAX_TICKS} controller ticks = {MAX_TICKS * dt:g} s at pg.dt = {dt:g} s", self.duration)
        require(self.duration / h <= MAX_PLANT_STEPS, "duration",
                f"must be <= {MAX_PLANT_STEPS} plant steps = {MAX_PLANT_STEPS * h:g} s at sim.time_step = {h:g} s",
                self.duration)
        fs = self.plan.footsteps
        require(fs.zmp_inward_offset < self.robot.sole_half_width, "plan.footsteps.zmp_inward_offset",
                f"must be < robot.sole_half_width = {self.robot.sole_half_width:g} m", fs.zmp_inward_offset)


def validate(cfg: ScenarioConfig) -> ScenarioConfig:
    """Check every field's range and the rules between fields; raise ConfigError naming the first bad field."""
    return cfg.validate()


# ---------------------------------------------------------------------------------------------------- loading
LOAD_ERRORS = (RuntimeError, ValueError, TypeError, KeyError, AttributeError, IndexError, UnicodeDecodeError)


def load_typed(schema, path: str | Path | None = None, data: str | None = None, name: str | None = None):
    """``yaml_load_typed`` of a file (or a YAML string) into ``schema``, validated; every failure is a ConfigError
    that names the file (as ``name``, default its path)."""
    import yaml
    from pydrake.common.yaml import yaml_load_typed

    where = f"{name or path}: " if (name or path) is not None else ""
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"{path}: no such file" if not p.exists() else f"{path}: not a file")
        try:
            data = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError(f"{path}: cannot be read ({e})") from e
    try:
        parsed = yaml.safe_load(data)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or type(e).__name__
        raise ConfigError(f"{where}YAML syntax error{at}: {problem}") from e
    if parsed is None:
        parsed, data = {}, "{}"
    if not isinstance(parsed, dict):
        raise ConfigError(f"{where}must be a YAML mapping of fields, got a {type(parsed).__name__}")
    try:
        section_data(schema, parsed)
    except ConfigError as e:
        raise ConfigError(f"{where}{e}") from e
    try:
        obj = yaml_load_typed(schema=schema, data=data)
    except LOAD_ERRORS as e:
        raise ConfigError(f"{where}{_load_message(e)}") from e
    try:
        return obj.validate()
    except ConfigError as e:
        raise ConfigError(f"{where}{e}") from e


def _load_message(e: Exception) -> str:
    text = " ".join(str(e).split())
    return text if len(text) <= 300 else text[:297] + "..."


def load_scenario(path: str | Path | None = None, data: str | None = None) -> ScenarioConfig:
    """Load and validate a scenario from a YAML file (or a YAML string)."""
    return load_typed(ScenarioConfig, path, data)


def load_model(schema, name: str):
    """models/<name>.yaml into ``schema``, validated."""
    return load_typed(schema, MODELS_DIR / f"{name}.yaml", name=f"models/{name}.yaml")


def resolve_scenario_path(name_or_path: str) -> Path:
    """A scenario name (file stem in diagrams/) or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if p.is_file():
            return p
        if p.exists():
            raise ConfigError(f"{name_or_path}: not a file")
    candidate = DIAGRAMS_DIR / f"{name_or_path}.yaml"
    if "/" not in name_or_path and candidate.is_file():
        return candidate
    names = scenario_names()
    raise ConfigError(f"unknown scenario {name_or_path!r}: not a YAML file, and not one of {names}")


def scenario_names() -> list[str]:
    return sorted(f.stem for f in DIAGRAMS_DIR.glob("*.yaml"))


def dump_scenario(cfg: ScenarioConfig) -> str:
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(cfg)
