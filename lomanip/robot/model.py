"""A robot model's data: its model file (``RobotModel``; a name in the model folders or a path, see
lomanip.config.paths) found and validated, and its URDF: a file of the installed Python distribution it names (never
copied into this repository) or one beside the model file."""

from __future__ import annotations

import functools
import importlib.metadata
from pathlib import Path, PurePosixPath

import yaml
from pydrake.common.yaml import yaml_dump_typed

from lomanip.config.loading import load_typed, model_file
from lomanip.config.models import RobotModel
from lomanip.config.schema import ConfigError

DEFAULT_ROBOT = "jvrc1"  # the robot of a scenario whose robot.name is ""


def load_robot_model(name: str = "") -> RobotModel:
    """The robot model file ``name`` (a name in the model folders or a path to a .yaml file; "": the default
    robot's), validated (ConfigError naming the file and the field); a model file that is not a robot's (an
    object's: no ``urdf:``) is a ConfigError saying so. Loaded once per file and process."""
    path, label = model_file(name or DEFAULT_ROBOT)
    return _load_robot_file(path, label, name)


@functools.lru_cache(maxsize=None)
def _load_robot_file(path: Path, label: str, name: str) -> RobotModel:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        data = None  # load_typed says what is wrong
    if isinstance(data, dict) and "urdf" not in data:
        raise ConfigError(f"{name!r} is not a robot model: {label} has no urdf section")
    model = load_typed(RobotModel, path, name=label)
    # not fields: the file's name for the messages of the URDF checks, and its folder (where ``urdf.file`` is)
    model.source, model.folder = label, path.resolve().parent
    return model


_KEYS: dict[int, tuple[RobotModel, str]] = {}


def model_key(model: RobotModel) -> str:
    """A hashable key of the model's data for the caches (and a study's run hash): its YAML, and the folder its
    ``urdf.file`` is in (dumped once per model object; a model is never changed once loaded: a changed one is a new
    object, ``dataclasses.replace``)."""
    held = _KEYS.get(id(model))
    if held is None or held[0] is not model:
        where = f"# urdf folder: {getattr(model, 'folder', '')}\n" if model.urdf.file else ""
        held = _KEYS[id(model)] = (model, yaml_dump_typed(model) + where)
    return held[1]


def urdf_path(model: RobotModel) -> Path:
    """The robot's URDF: in its installed distribution (a ConfigError saying what to install when it is absent, or
    when ``urdf.path`` is not one of the distribution's files), or ``urdf.file`` beside the model file (which must
    stay inside the model file's folder, symbolic links resolved)."""
    src, where = model.urdf, getattr(model, "source", "the robot model")
    if src.file:
        folder = getattr(model, "folder", None)
        if folder is None:
            raise ConfigError(f"{where}: urdf.file: the model was not loaded from a file, so {src.file!r} is "
                              "relative to nothing")
        path = (folder / src.file).resolve()
        if not path.is_relative_to(folder):
            raise ConfigError(f"{where}: urdf.file: {src.file!r} leads out of the model file's folder {folder}")
        if not path.is_file():
            raise ConfigError(f"{where}: urdf.file: no such file {path}")
        return path
    install = f"pip install -e '.[{src.extra}]'" if src.extra else f"pip install {src.distribution}"
    try:
        dist = importlib.metadata.distribution(src.distribution)
    except importlib.metadata.PackageNotFoundError:
        raise ConfigError(f"robot {model.description or src.path!r} needs the Python package {src.distribution}, "
                          f"which is not installed: {install}") from None
    files = _distribution_files(src.distribution)
    if files is not None and str(PurePosixPath(src.path)) not in files:
        raise ConfigError(f"{where}: urdf.path: {src.path!r} is not a file of {src.distribution} {dist.version}")
    path = Path(str(dist.locate_file(src.path)))
    if not path.is_file():
        raise ConfigError(f"{src.distribution} {dist.version} has no {src.path} (urdf.path of the robot model)")
    return path


@functools.lru_cache(maxsize=None)
def _distribution_files(distribution: str) -> frozenset[str] | None:
    """The files the installed distribution records (None when it records none: then any path inside it)."""
    files = importlib.metadata.distribution(distribution).files
    return None if files is None else frozenset(str(PurePosixPath(str(f))) for f in files)


def robot_available(name: str) -> bool:
    """Whether models/<name>.yaml's URDF is installed (for the tests that skip without it)."""
    try:
        urdf_path(load_robot_model(name))
    except ConfigError:
        return False
    return True
