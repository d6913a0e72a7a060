"""Dataclass schemas for everything a YAML file can say, split by owner, each section validating itself.

- ``schema``: ConfigError, the field helpers that carry ranges, ``Section.validate``;
- ``scenario``: ScenarioConfig (the top level of diagrams/*.yaml), dumping, scenario names;
- ``loading``: YAML files into the schemas, validated;
- ``plan``: the feet midpoint, footsteps, hand tasks and wrench profiles;
- ``objects``: the manipulated object and the floor it touches;
- ``controller``: the blocks' sections (pg, st, qp, damping, hand_impedance, ik);
- ``sim``: the simulated world;
- ``models``: the robot section and the schemas of the files in models/.

Angles in YAML are in degrees (fields ending in ``_deg``); everything else is SI. Nothing here imports the domain
modules; each of those imports its own section. Of Drake, ``loading`` and ``scenario`` import its typed YAML
(``pydrake.common.yaml``: files are loaded into and dumped from the dataclasses with it), so importing this package
imports that much; ``schema`` and the section modules import neither Drake nor PyYAML.
"""

from lomanip.config.controller import (ControllerConfig, FootDampingConfig, HandImpedanceConfig, IkConfig, PgConfig,
                                      StConfig, WrenchQpConfig)
from lomanip.config.models import FootModel, HandModel, RobotConfig, RobotModel
from lomanip.config.objects import (FloorConfig, FloorRegionConfig, FrictionChangeConfig, GraspConfig, ObjectConfig,
                                    ObjectParamsConfig, TerrainConfig)
from lomanip.config.paths import DIAGRAMS_DIR, MODELS_DIR, REPO_ROOT
from lomanip.config.plan import (FootstepEntryConfig, FootstepsConfig, HandConfig, PlanConfig, StepLimitsConfig,
                                     WrenchLevelConfig, WrenchProfileConfig, WrenchSinusoidConfig)
from lomanip.config.loading import load_model, load_typed
from lomanip.config.scenario import (AnalysisConfig, ScenarioConfig, WindowConfig, dump_scenario, load_scenario,
                                     resolve_scenario_path, scenario_names, validate)
from lomanip.config.schema import ConfigError
from lomanip.config.sim import BodyLoadConfig, SimConfig

__all__ = [
    "AnalysisConfig", "BodyLoadConfig", "ConfigError", "ControllerConfig", "DIAGRAMS_DIR", "FloorConfig", "FloorRegionConfig",
    "FootDampingConfig", "FootModel", "FootstepEntryConfig", "FootstepsConfig", "FrictionChangeConfig", "GraspConfig",
    "HandConfig", "HandImpedanceConfig", "HandModel", "IkConfig", "MODELS_DIR", "ObjectConfig", "ObjectParamsConfig",
    "PgConfig", "PlanConfig", "REPO_ROOT", "TerrainConfig",
    "RobotConfig", "RobotModel", "ScenarioConfig", "SimConfig", "StConfig", "StepLimitsConfig", "WindowConfig",
    "WrenchLevelConfig", "WrenchProfileConfig", "WrenchQpConfig", "WrenchSinusoidConfig", "dump_scenario",
    "load_model", "load_scenario", "load_typed", "resolve_scenario_path", "scenario_names", "validate",
]
