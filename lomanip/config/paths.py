"""Where the package's data lives (scenarios in diagrams/, model files in models/) and where a model file named in a
scenario is found.

A model reference (``robot.name``, ``object.model``) is either a *name*, the stem of a YAML file found in the
folders of ``LOMANIP_MODEL_PATH`` (``os.pathsep``-separated, searched in order) and then in the package's models/,
or a *path* to a ``.yaml`` file (anything with a ``/`` or ending in ``.yaml``): a scenario file's relative paths are
relative to that file's folder, a ``--set`` one to the current directory."""

import os
import re
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent.parent
DIAGRAMS_DIR = REPO_ROOT / "diagrams"
MODELS_DIR = REPO_ROOT / "models"
MODEL_PATH_ENV = "LOMANIP_MODEL_PATH"  # user folders of model files, searched before models/
MODEL_SUFFIXES = (".yaml", ".yml")
NAME_PATTERN = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_-]*$")  # a model or scenario name: a file stem, no path


def model_dirs() -> list[Path]:
    """The folders a model name is looked up in, in order: ``$LOMANIP_MODEL_PATH``'s, then the package's models/."""
    user = [Path(p).expanduser() for p in os.environ.get(MODEL_PATH_ENV, "").split(os.pathsep) if p.strip()]
    return [*user, MODELS_DIR]


def is_model_path(ref: str) -> bool:
    """Whether the model reference ``ref`` is a path (rather than a name)."""
    return "/" in ref or os.sep in ref or ref.endswith(MODEL_SUFFIXES)


def absolute_model_ref(ref, folder: Path):
    """``ref`` with a relative path made absolute against ``folder``; a name (or any non-string) as it is."""
    if not isinstance(ref, str) or not is_model_path(ref) or Path(ref).expanduser().is_absolute():
        return ref
    return os.path.normpath(os.path.join(os.path.abspath(folder), ref))


def model_names() -> list[str]:
    """Every model name that can be looked up (``model_dirs()``'s YAML files' stems), sorted."""
    names = set()
    for d in model_dirs():
        if d.is_dir():
            names.update(p.stem for p in d.iterdir() if p.suffix in MODEL_SUFFIXES and NAME_PATTERN.match(p.stem))
    return sorted(names)


def find_model(ref: str) -> Path | None:
    """The model file of the reference ``ref`` (a name looked up in ``model_dirs()``, or a path to an existing
    ``.yaml`` file); None when there is none."""
    if not isinstance(ref, str) or not ref:
        return None
    if is_model_path(ref):
        p = Path(ref).expanduser()
        return p if p.suffix in MODEL_SUFFIXES and p.is_file() else None
    if not NAME_PATTERN.match(ref):
        return None
    for d in model_dirs():
        for suffix in MODEL_SUFFIXES:
            p = d / f"{ref}{suffix}"
            if p.is_file():
                return p
    return None


def folder_label(folder: Path) -> str:
    """How messages name a model folder: ``models/`` for the package's own, else its path."""
    return "models/" if folder == MODELS_DIR else f"{folder}/"


def model_label(path: Path) -> str:
    """How messages name the model file ``path``: ``models/<name>.yaml`` for the package's own, else its path."""
    return folder_label(path.parent) + path.name if path.parent == MODELS_DIR else str(path)
