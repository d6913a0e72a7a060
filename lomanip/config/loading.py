"""Loading YAML files into the schemas: PyYAML's safe loader, the keys and value types checked against the schema
by YAML path, then ``pydrake.common.yaml.yaml_load_typed`` and ``Section.validate``. Every failure is a
``ConfigError`` naming the file and the field."""

from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from lomanip.config.paths import find_model, model_label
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
    parsed = parse_yaml(data, where)
    if parsed is None:
        if path is not None:
            raise ConfigError(f"{where}is empty (a scenario or model file lists its fields; an empty mapping {{}} "
                              "takes every default)")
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


MAX_YAML_BYTES = 1_000_000  # a scenario, model or study file
MAX_YAML_VALUES = 100_000  # values in it once its aliases (*name) are expanded


def parse_yaml(text: str, where: str = ""):
    """PyYAML's safe load of ``text``, bounded: at most MAX_YAML_BYTES, and at most MAX_YAML_VALUES values once its
    aliases are expanded (a kilobyte of nested aliases otherwise expands to billions, and every later step, the
    typed load, a check, an error message, walks them). ``where``: the prefix of the errors (``"file.yaml: "``)."""
    if len(text) > MAX_YAML_BYTES:
        raise ConfigError(f"{where}{len(text)} characters: at most {MAX_YAML_BYTES}")
    try:
        parsed = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(e, "problem", None) or type(e).__name__
        raise ConfigError(f"{where}YAML syntax error{at}: {problem}") from e
    except RecursionError:
        raise ConfigError(f"{where}nests too deeply (lists or mappings thousands of levels deep)") from None
    n = _expanded_size(parsed)
    if n is None or n > MAX_YAML_VALUES:
        what = ("nests too deeply or refers to itself through an alias" if n is None
                else f"expands to {n} values or more through its aliases")
        raise ConfigError(f"{where}{what}: at most {MAX_YAML_VALUES} values (write the values out)")
    return parsed


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that gives one key twice (the safe loader keeps the last silently:
    ``base: stand`` then ``base: walk`` would run walk); a key merged in by ``<<`` may still be given again."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # ``<<: *base``: its keys may be given again here
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:  # an unhashable key: the base loader says so
                continue
            if duplicate:
                mark = key_node.start_mark
                raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice", mark)
        return super().construct_mapping(node, deep)


def _expanded_size(value) -> int | None:
    """The number of values in ``value`` with every shared (aliased) list or mapping counted each time it appears,
    computed once per distinct container; None when a container contains itself."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(v) -> int:
        if not isinstance(v, (list, dict)):
            return 1
        key = id(v)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise RecursionError
        active.add(key)
        children = [*v.keys(), *v.values()] if isinstance(v, dict) else v
        total = 1
        for c in children:
            total += size(c)
            if total > MAX_YAML_VALUES:
                break  # enough to refuse: no need to count the rest
        active.discard(key)
        sizes[key] = total
        return total

    try:
        return size(value)
    except RecursionError:  # a container in itself, or nested deeper than Python's stack
        return None


def _load_message(e: Exception) -> str:
    text = " ".join(str(e).split())
    return text if len(text) <= 300 else text[:297] + "..."


def model_file(ref: str) -> tuple[Path, str]:
    """The model file of the reference ``ref`` (a name or a path: lomanip.config.paths) and how messages name it; a
    ConfigError when there is none."""
    path = find_model(ref)
    if path is None:
        raise ConfigError(f"no model file {ref!r} (a name in the model folders, or a path to a .yaml file)")
    return path, model_label(path)


def load_model(schema, ref: str):
    """The model file of ``ref`` (a name or a path) into ``schema``, validated; the errors name the file."""
    path, label = model_file(ref)
    return load_typed(schema, path, name=label)
