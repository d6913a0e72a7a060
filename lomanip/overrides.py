"""``--set key=value`` overrides of a scenario config, checked before anything is built.

``key`` is a dotted field path, with list indices where a field is a list (``st.k_p``, ``plan.midpoint``,
``floor.regions[1].friction``, ``object.waypoints[2][0]``, and a mapping's entry, added or replaced:
``object.params.flange_radius``). ``value`` is one value of that field's type: a number,
true or false, a string (taken verbatim), a list (``[0.1, 0.2, 0.0]``), or for a list of sections a list of mappings.
It is parsed on its own, so it can never set any field but the one its key names.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import typing

import yaml
from pydrake.common.yaml import yaml_load_typed

from lomanip.config.loading import parse_yaml
from lomanip.config.scenario import ScenarioConfig, validate
from lomanip.config.schema import MOVED_FIELDS, ConfigError, unwrap_optional, type_name, typed_value

RECORDED_SECTIONS = ("robot_layer",)  # written by lomanip.resolve, read back from a run's config.yaml
_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


def _field_names(obj) -> list[str]:
    return [f.name for f in dataclasses.fields(obj)]


def _build(value, t):
    """Checked data as the objects of the schema type ``t`` (sections made by the typed YAML loader)."""
    t, _ = unwrap_optional(t)
    if dataclasses.is_dataclass(t) and isinstance(value, dict):
        return yaml_load_typed(schema=t, data=yaml.safe_dump(value))
    if typing.get_origin(t) is list and isinstance(value, list):
        (item,) = typing.get_args(t)
        return [_build(v, item) for v in value]
    return value


def _parse_key(key: str) -> list[tuple[str, list[int]]]:
    tokens = []
    for part in key.split("."):
        m = _TOKEN.match(part)
        if m is None:
            raise ConfigError(f"--set {key}: {part!r} is not a field name (letters, digits, _; list entries as name[i])")
        tokens.append((m.group(1), [int(i) for i in re.findall(r"\d+", m.group(2))]))
    return tokens


def _locate(cfg: ScenarioConfig, key: str):
    """The container of the field ``key`` names, how to set it, and its type."""
    obj, obj_type, path = cfg, ScenarioConfig, []
    tokens = _parse_key(key)
    if tokens[0][0] in RECORDED_SECTIONS:
        raise ConfigError(f"--set {key}: {tokens[0][0]} is what resolving the scenario records (which fields came "
                          "from the robot model), not a setting")
    for n, (name, indices) in enumerate(tokens):
        where = ".".join(path) or "the top level"
        mapping_type, _ = unwrap_optional(obj_type)
        if isinstance(obj, dict) and typing.get_origin(mapping_type) is dict:  # a mapping's entry: added or replaced
            t = typing.get_args(mapping_type)[1]
            if name not in obj and n < len(tokens) - 1:
                raise ConfigError(f"--set {key}: {where} has no entry {name!r} (it has {sorted(obj)})")
            child = obj.get(name)
        elif not (dataclasses.is_dataclass(obj) and not isinstance(obj, type)):
            raise ConfigError(f"--set {key}: {where} is {type_name(type(obj))}, it has no field {name!r}")
        elif name not in _field_names(obj):
            old = ".".join(path + [name])
            moved = f" (it is {MOVED_FIELDS[old]} now)" if old in MOVED_FIELDS else ""
            raise ConfigError(f"--set {key}: unknown key {name!r} in {where}{moved}; allowed: {_field_names(obj)}")
        else:
            t = typing.get_type_hints(type(obj))[name]
            child = getattr(obj, name)
        path.append(name)
        parent, setter_key = obj, name
        for i in indices:
            t, _ = unwrap_optional(t)
            if typing.get_origin(t) is not list or child is None:
                raise ConfigError(f"--set {key}: {'.'.join(path)} is not a list")
            if i >= len(child):
                raise ConfigError(f"--set {key}: {'.'.join(path)} has {len(child)} entries, no [{i}]")
            (t,) = typing.get_args(t)
            parent, setter_key = child, i
            child = child[i]
            path[-1] += f"[{i}]"
        last = n == len(tokens) - 1
        if last:
            return parent, setter_key, t
        obj, obj_type = child, t
    raise ConfigError(f"--set {key}: empty key")


def _parse_value(key: str, text: str, t):
    base, _ = unwrap_optional(t)
    if base is str:
        return text  # verbatim: a string field takes the text as it is
    if dataclasses.is_dataclass(base):
        raise ConfigError(f"--set {key}: is a section; set one of its fields ({key}.NAME=VALUE)")
    try:
        value = parse_yaml(text)  # bounded: no alias bomb, no nesting thousands deep
    except ConfigError as e:
        shown = text if len(text) <= 80 else text[:77] + "..."
        raise ConfigError(f"--set {key}={shown}: not one YAML value ({e})") from None
    try:
        return _build(typed_value(value, t, key), t)
    except ConfigError as e:
        raise ConfigError(f"--set {key}={text}: {e}") from e


def _assign(cfg: ScenarioConfig, key: str, text: str) -> None:
    parent, name, t = _locate(cfg, key)
    value = _parse_value(key, text, t)
    if isinstance(parent, (list, dict)):
        parent[name] = value
    else:
        setattr(parent, name, value)


def apply_overrides(cfg: ScenarioConfig, assignments: list[str]) -> ScenarioConfig:
    """A copy of ``cfg`` with each ``key=value`` applied, then validated as a whole (so that fields that must agree,
    like controller.period and sim.time_step, can be set together); ``cfg`` itself is not changed. A range error
    names the ``--set`` that gave the value."""
    out = copy.deepcopy(cfg)
    applied = []
    for item in assignments:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE")
        key, text = item.split("=", 1)
        key, text = key.strip(), text.strip()
        _assign(out, key, text)
        applied.append((key, text))
    try:
        validate(out)
    except ConfigError as e:
        field = str(e).split(":", 1)[0]
        for key, text in reversed(applied):
            if field == key or field.startswith(key + ".") or field.startswith(key + "["):
                raise ConfigError(f"--set {key}={text}: {e}") from e
        raise
    return out
