"""``--set key=value`` overrides of a scenario config, checked before anything is simulated."""

from __future__ import annotations

import dataclasses
import json
import typing

from lomanip.config import ConfigError, ScenarioConfig, validate


def _field_names(cls) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def check_key(key: str):
    """The type of the field ``key`` (dotted) names in ScenarioConfig; ConfigError listing the allowed keys if none."""
    cls = ScenarioConfig
    path = []
    for part in key.split("."):
        if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
            raise ConfigError(f"--set {key}: {'.'.join(path)} has no sub-fields")
        hints = typing.get_type_hints(cls)
        if part not in hints:
            where = ".".join(path) or "the top level"
            raise ConfigError(f"--set {key}: unknown key {part!r} in {where}; allowed: {_field_names(cls)}")
        path.append(part)
        cls = hints[part]
    return cls


def apply_overrides(cfg: ScenarioConfig, assignments: list[str]) -> ScenarioConfig:
    """Return a copy of ``cfg`` with each ``key=value`` applied (value in YAML syntax), validated."""
    from pydrake.common.yaml import yaml_load_typed

    out = cfg
    for item in assignments:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value")
        key, value = item.split("=", 1)
        key = key.strip()
        field_type = check_key(key)
        parts = key.split(".")
        doc = json.dumps(value.strip()) if field_type is str else value.strip()
        for p in reversed(parts):
            doc = f"{{{p}: {doc}}}"
        try:
            out = yaml_load_typed(schema=ScenarioConfig, data=doc, defaults=out)
        except (RuntimeError, ValueError) as e:
            raise ConfigError(f"--set {key}={value}: {e}") from e
        try:
            validate(out)
        except ConfigError as e:
            raise ConfigError(f"--set {key}={value}: {e}") from e
    return out
