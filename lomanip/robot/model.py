"""A robot model's data: ``models/<robot>.yaml`` (``RobotModel``) found by name and validated, and the URDF of the
installed Python distribution it names (never copied into this repository)."""

from __future__ import annotations

import functools
import importlib.metadata
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed

from lomanip.config.loading import load_model
from lomanip.config.models import RobotModel
from lomanip.config.paths import MODELS_DIR
from lomanip.config.schema import ConfigError

DEFAULT_ROBOT = "jvrc1"  # the robot of a scenario whose robot.name is ""


@functools.lru_cache(maxsize=None)
def load_robot_model(name: str = "") -> RobotModel:
    """models/<name>.yaml ("": the default robot's), validated (ConfigError naming the file and the field); a model
    file that is not a robot's (an object's: no ``urdf:``) is a ConfigError saying so."""
    name = name or DEFAULT_ROBOT
    path = MODELS_DIR / f"{name}.yaml"
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        data = None  # load_model says what is wrong
    if isinstance(data, dict) and "urdf" not in data:
        raise ConfigError(f"{name!r} is not a robot model: models/{name}.yaml has no urdf section")
    model = load_model(RobotModel, name)
    model.source = f"models/{name}.yaml"  # for the messages of the URDF checks (not a field: not in the cache key)
    return model


_KEYS: dict[int, tuple[RobotModel, str]] = {}


def model_key(model: RobotModel) -> str:
    """A hashable key of the model's data for the caches (and a study's run hash): its YAML (dumped once per model
    object; a model is never changed once loaded: a changed one is a new object, ``dataclasses.replace``)."""
    held = _KEYS.get(id(model))
    if held is None or held[0] is not model:
        held = _KEYS[id(model)] = (model, yaml_dump_typed(model))
    return held[1]


def urdf_path(model: RobotModel) -> Path:
    """The robot's URDF in its installed distribution; a ConfigError saying what to install when it is absent."""
    src = model.urdf
    install = f"pip install -e '.[{src.extra}]'" if src.extra else f"pip install {src.distribution}"
    try:
        dist = importlib.metadata.distribution(src.distribution)
    except importlib.metadata.PackageNotFoundError:
        raise ConfigError(f"robot {model.description or src.path!r} needs the Python package {src.distribution}, "
                          f"which is not installed: {install}") from None
    path = Path(str(dist.locate_file(src.path)))
    if not path.is_file():
        raise ConfigError(f"{src.distribution} {dist.version} has no {src.path} (urdf.path of the robot model)")
    return path


def robot_available(name: str) -> bool:
    """Whether models/<name>.yaml's URDF is installed (for the tests that skip without it)."""
    try:
        urdf_path(load_robot_model(name))
    except ConfigError:
        return False
    return True
