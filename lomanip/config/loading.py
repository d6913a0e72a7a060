"""Loading YAML files into the schemas: PyYAML's safe loader, the keys and value types checked against the schema
by YAML path, then ``pydrake.common.yaml.yaml_load_typed`` and ``Section.validate``. Every failure is a
``ConfigError`` naming the file and the field."""

from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from lomanip.config.paths import MODELS_DIR
from lomanip.config.schema import ConfigError, section_data

LOAD_ERRORS = (RuntimeError, ValueError, TypeError, KeyError, AttributeError, IndexError, UnicodeDecodeError)


def load_typed(schema, path: str | Path | None = None, data: str | None = None, name: str | None = None):
    """``yaml_load_typed`` of a file (or a YAML string) into ``schema``, validated; every failure is a ConfigError
    that names the file (as ``name``, default its path)."""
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


def load_model(schema, name: str):
    """models/<name>.yaml into ``schema``, validated."""
    return load_typed(schema, MODELS_DIR / f"{name}.yaml", name=f"models/{name}.yaml")
