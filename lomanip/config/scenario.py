"""A scenario: the top-level schema of diagrams/*.yaml, its cross-section rules, and loading, dumping and naming."""


import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed

from lomanip.config.controller import (DT_MAX, ControllerConfig, FootDampingConfig, HandImpedanceConfig, IkConfig,
                                      PgConfig, StConfig, WrenchQpConfig)
from lomanip.config.models import RobotConfig
from lomanip.config.objects import FloorConfig, ObjectConfig
from lomanip.config.paths import DIAGRAMS_DIR, absolute_model_ref
from lomanip.config.plan import T_MAX, PlanConfig
from lomanip.config.loading import load_typed, parse_yaml
from lomanip.config.schema import ConfigError, Section, num, require, sections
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


# the scenario fields a robot model fills when a scenario leaves them empty (lomanip.resolve): dotted path -> the
# value that means "the robot model's"
ROBOT_FIELDS = {
    "robot.name": "",
    "robot.mass": 0.0,
    "robot.sole_half_length": None,
    "robot.sole_half_width": None,
    "plan.com_height": None,
    "plan.footsteps.limits.nominal_width": None,
    "plan.footsteps.limits.min_width": None,
    "plan.footsteps.zmp_inward_offset": None,
    "sim.fall_height": None,
    "st.zmp_lag_rho": 0.0,
}


@dataclass
class RobotLayerConfig(Section):
    """What the resolution of this scenario took from its robot's model (``lomanip.resolve`` writes it; a run's
    config.yaml holds it): the robot ``name``, the controller ``period`` it was taken at, and the ``fields`` whose
    values are that model's. Resolving the scenario again for another robot (``--set robot.name=...``) or period
    (``--set controller.period=...``) gives those fields the new robot's values at the new period; a field whose
    value was changed since keeps it. Empty (the default): nothing taken yet."""

    name: str = ""
    period: float = num(0.0, 0.0, DT_MAX, "s")
    fields: list[str] = field(default_factory=list)

    def check(self, path: str) -> None:
        unknown = [f for f in self.fields if f not in ROBOT_FIELDS]
        require(not unknown, f"{path}.fields", f"must name fields a robot model fills ({list(ROBOT_FIELDS)})",
                unknown)
        require(not self.fields or (bool(self.name) and self.period > 0.0), path,
                "must give the robot's name and the period its fields were taken at", [self.name, self.period])


@dataclass
class ScenarioConfig(Section):
    description: str = ""
    duration: float = num(10.0, 0.0, DURATION_MAX, "s", lo_open=True)
    robot: RobotConfig = field(default_factory=RobotConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    plan: PlanConfig = field(default_factory=PlanConfig)
    pg: PgConfig = field(default_factory=PgConfig)
    st: StConfig = field(default_factory=StConfig)
    qp: WrenchQpConfig = field(default_factory=WrenchQpConfig)
    damping: FootDampingConfig = field(default_factory=FootDampingConfig)
    ik: IkConfig = field(default_factory=IkConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    analysis: AnalysisConfig = field(default_factory=AnalysisConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    floor: FloorConfig = field(default_factory=FloorConfig)
    hand_impedance: HandImpedanceConfig = field(default_factory=HandImpedanceConfig)
    robot_layer: RobotLayerConfig = field(default_factory=RobotLayerConfig)

    def check(self, path: str) -> None:
        dt, h = self.controller.period, self.sim.time_step
        require(h <= dt + 1e-15, "sim.time_step", f"must be <= controller.period = {dt:g} s", h)
        ratio = dt / h
        require(abs(ratio - round(ratio)) < 1e-9, "sim.time_step", f"must divide controller.period = {dt:g} s", h)
        require(self.pg.horizon >= 10 * dt - 1e-12, "pg.horizon", f"must be >= 10 controller.period = {10 * dt:g} s",
                self.pg.horizon)
        require(self.duration / dt <= MAX_TICKS, "duration",
                f"must be <= {MAX_TICKS} controller ticks = {MAX_TICKS * dt:g} s at controller.period = {dt:g} s",
                self.duration)
        require(self.duration / h <= MAX_PLANT_STEPS, "duration",
                f"must be <= {MAX_PLANT_STEPS} plant steps = {MAX_PLANT_STEPS * h:g} s at sim.time_step = {h:g} s",
                self.duration)
        fs = self.plan.footsteps
        if self.robot.sole_half_width is None or fs.zmp_inward_offset is None:
            return  # checked again once the robot model's is in (lomanip.resolve)
        require(fs.zmp_inward_offset < self.robot.sole_half_width, "plan.footsteps.zmp_inward_offset",
                f"must be < robot.sole_half_width = {self.robot.sole_half_width:g} m", fs.zmp_inward_offset)


def validate(cfg: ScenarioConfig) -> ScenarioConfig:
    """Check every field's range and the rules between fields; raise ConfigError naming the first bad field."""
    return cfg.validate()


# ---------------------------------------------------------------------------------------------------- loading
MAX_BASE_DEPTH = 16  # scenarios in a chain of ``base:`` (each is loaded and checked on its own)


def load_scenario(path: str | Path | None = None, data: str | None = None) -> ScenarioConfig:
    """Load and validate a scenario from a YAML file (or a YAML string). A top-level ``base: NAME`` makes it extend
    the scenario NAME (a name in diagrams/, or a path, relative to the extending file's folder): the base's fields,
    with this file's on top (mappings merged key by key, any other value replaced), at most MAX_BASE_DEPTH deep. A
    model file given as a relative path (``robot.name``, ``object.model``) is relative to the folder of the file that
    gives it (the current directory for a YAML string)."""
    raw = _raw_mapping(path, data)
    if raw is None:
        return load_typed(ScenarioConfig, path, data)
    moved = _absolute_models(raw, Path(path).parent if path is not None else Path.cwd())
    if "base" not in raw and not moved:
        return load_typed(ScenarioConfig, path, data)
    merged = _with_bases(raw, str(path) if path is not None else "the scenario", []) if "base" in raw else raw
    return load_typed(ScenarioConfig, data=yaml.safe_dump(merged, sort_keys=False),
                      name=str(path) if path is not None else None)


def _model_fields() -> tuple[tuple[str, str], ...]:
    """(section, field) of every model-file field of a scenario (``schema.model_name``)."""
    out = []
    for s in dataclasses.fields(ScenarioConfig):
        section = s.default_factory() if s.default_factory is not dataclasses.MISSING else None
        if dataclasses.is_dataclass(section):
            out += [(s.name, f.name) for f in dataclasses.fields(section) if "model_ref" in f.metadata]
    return tuple(out)


def absolute_models(cfg: ScenarioConfig, folder: Path) -> ScenarioConfig:
    """``cfg`` with its model files given as relative paths made absolute against ``folder`` (in place)."""
    for section, name in _model_fields():
        part = getattr(cfg, section)
        setattr(part, name, absolute_model_ref(getattr(part, name), folder))
    return cfg


def _absolute_models(raw: dict, folder: Path) -> bool:
    """The raw mapping's model files given as relative paths made absolute against ``folder``; whether any was."""
    moved = False
    for section, name in _model_fields():
        part = raw.get(section)
        if isinstance(part, dict) and name in part:
            new = absolute_model_ref(part[name], folder)
            moved |= new != part[name]
            part[name] = new
    return moved


def _raw_mapping(path, data):
    """The file's top-level mapping, or None when it is not one (load_typed then reports what is wrong)."""
    try:
        text = Path(path).read_text(encoding="utf-8") if path is not None else data
        out = parse_yaml(text)  # bounded before a base is merged into it
    except (OSError, UnicodeDecodeError, ConfigError):
        return None
    return out if isinstance(out, dict) else None


def _with_bases(raw: dict, where: str, chain: list) -> dict:
    base = raw.pop("base")
    if not isinstance(base, str) or not base:
        raise ConfigError(f"{where}: base: must name a scenario, got {base!r}")
    if len(chain) >= MAX_BASE_DEPTH:
        raise ConfigError(f"{where}: base: a chain of more than {MAX_BASE_DEPTH} bases (through "
                          f"{[p.stem for p in chain[:3]]} ...): at most {MAX_BASE_DEPTH}")
    here = Path(where).parent if where != "the scenario" else Path.cwd()
    try:
        beside = here / base
        base_path = resolve_scenario_path(str(beside) if beside.is_file() else base)
    except ConfigError as e:
        raise ConfigError(f"{where}: base: {e}") from None
    if base_path.resolve() in chain:
        raise ConfigError(f"{where}: base: {base!r} extends itself (through {[p.stem for p in chain]})")
    parent = _raw_mapping(base_path, None)
    if parent is None:
        load_typed(ScenarioConfig, base_path)  # raises naming what is wrong with the base
        parent = {}
    _absolute_models(parent, base_path.parent)
    if "base" in parent:
        parent = _with_bases(parent, str(base_path), chain + [base_path.resolve()])
    try:  # a base must be a valid scenario by itself: its errors name its own file
        load_typed(ScenarioConfig, data=yaml.safe_dump(parent, sort_keys=False), name=str(base_path))
    except ConfigError as e:
        raise ConfigError(f"{where}: base: {e}") from None
    return _merge(parent, raw)


def _merge(under: dict, over: dict) -> dict:
    out = dict(under)
    for key, value in over.items():
        out[key] = _merge(under[key], value) if isinstance(value, dict) and isinstance(under.get(key), dict) else value
    return out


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
    return yaml_dump_typed(cfg)
