"""The machinery of the config schemas: fields that carry their allowed range, and validation by YAML path.

Each config dataclass derives from ``Section`` and declares its fields with the helpers below, so that a field's range
sits next to it::

    k_p: float = num(1.25, 0.0, 20.0)                     # a finite number in [0, 20]
    dt: float = num(0.002, 0.0005, 0.05, unit="s")
    kappa: str = choice("model", ("model", "one"))
    midpoint: list[float] = vector([0.0, 0.0, 0.0], lo=(-1e3, -1e3, -360.0), hi=(1e3, 1e3, 360.0))

``Section.validate(path)`` walks the fields: numbers must be finite and in range, choices one of theirs, vectors of
their length, nested sections and lists of sections are validated with their own paths (``plan.footsteps.steps[2]``);
then the section's ``check(path)`` runs the rules that relate fields. The first violation raises ``ConfigError``
naming the field's YAML path and its allowed range. Nothing here imports Drake or the domain modules.
"""


import dataclasses
import math
import typing
from dataclasses import dataclass, field
from typing import Any, Sequence

from lomanip.config.paths import MODEL_PATH_ENV, find_model, folder_label, is_model_path, model_dirs, model_names


class ConfigError(ValueError):
    """Bad input: a value outside its allowed range, a malformed file, a plan that cannot be followed. The message
    names the field (its YAML path) or the file, and what is allowed."""


def fail(path: str, allowed: str, value: Any = dataclasses.MISSING) -> None:
    got = "" if value is dataclasses.MISSING else f", got {_show(value)}"
    raise ConfigError(f"{path}: {allowed}{got}")


def require(cond: bool, path: str, allowed: str, value: Any = dataclasses.MISSING) -> None:
    if not cond:
        fail(path, allowed, value)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


# ---------------------------------------------------------------------------------------------------- ranges
def _num(v: float) -> str:
    """1e6 rather than 1e+06."""
    text = f"{v:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


@dataclass(frozen=True)
class Range:
    """The closed (or, per end, open) interval a number must lie in; both ends finite."""

    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False
    unit: str = ""

    def __post_init__(self):
        if not (math.isfinite(self.lo) and math.isfinite(self.hi) and self.lo <= self.hi):
            raise TypeError(f"a config range needs finite ends lo <= hi, got {self.lo}, {self.hi}")

    def contains(self, v: float) -> bool:
        if not math.isfinite(v):
            return False
        above = v > self.lo if self.lo_open else v >= self.lo
        below = v < self.hi if self.hi_open else v <= self.hi
        return above and below

    def describe(self) -> str:
        text = f"{'(' if self.lo_open else '['}{_num(self.lo)}, {_num(self.hi)}{')' if self.hi_open else ']'}"
        return f"{text} {self.unit}".rstrip()


def _ranges(lo, hi, n, lo_open, hi_open, unit) -> tuple[Range, ...]:
    los = lo if isinstance(lo, Sequence) else [lo] * n
    his = hi if isinstance(hi, Sequence) else [hi] * n
    units = unit if isinstance(unit, (list, tuple)) else [unit] * n
    return tuple(Range(a, b, lo_open, hi_open, u) for a, b, u in zip(los, his, units))


def num(default: float | None, lo: float, hi: float, unit: str = "", *, lo_open: bool = False, hi_open: bool = False,
        optional: bool = False):
    """A finite number in [lo, hi] (open ends with ``lo_open`` / ``hi_open``); ``optional``: or None."""
    return field(default=default, metadata={"range": Range(lo, hi, lo_open, hi_open, unit), "optional": optional})


def integer(default: int, lo: int, hi: int):
    """An integer in [lo, hi]."""
    return field(default=default, metadata={"range": Range(lo, hi), "integer": True})


def vector(default: Sequence[float] | None, lo, hi, unit="", *, n: int | None = None, lo_open: bool = False,
           hi_open: bool = False, optional: bool = False):
    """A list of ``n`` finite numbers (default: the default's length), each in its range (``lo``/``hi`` scalars or
    one per entry). ``optional``: None is allowed too (the field's default may then be None)."""
    length = n if n is not None else len(default)
    meta = {"range": _ranges(lo, hi, length, lo_open, hi_open, unit), "length": length, "optional": optional}
    if default is None:
        return field(default=None, metadata=meta)
    return field(default_factory=lambda: list(default), metadata=meta)


def rows(default: Sequence[Sequence[float]], width: int, lo, hi, unit="", *, min_rows: int = 0,
         max_rows: int = 10_000):
    """A list of rows of ``width`` finite numbers each (``lo``/``hi`` scalars or one per column)."""
    meta = {"range": _ranges(lo, hi, width, False, False, unit), "width": width, "min_rows": min_rows,
            "max_rows": max_rows}
    return field(default_factory=lambda: [list(r) for r in default], metadata=meta)


def choice(default: str, options: Sequence[str]):
    """One of ``options``."""
    return field(default=default, metadata={"choices": tuple(options)})




def model_name(default: str, optional: bool = False):
    """A model file: a name (looked up in ``$LOMANIP_MODEL_PATH``'s folders, then models/) or a path to a ``.yaml``
    file (lomanip.config.paths; ``optional``: or "", for a default chosen elsewhere)."""
    return field(default=default, metadata={"model_ref": True, "optional": optional})


def sections(factory=list, max_items: int = 1000):
    """A list (or dict) of sub-sections, at most ``max_items``."""
    return field(default_factory=factory, metadata={"max_items": max_items})


def numbers(lo: float, hi: float, unit: str = "", max_items: int = 1000):
    """A list of up to ``max_items`` finite numbers, each in [lo, hi] (any length: a grid's values)."""
    return field(default_factory=list, metadata={"max_items": max_items, "item": {"range": Range(lo, hi, unit=unit)}})


def mapping(item, max_items: int = 1000):
    """A dict from names to values, each value as the field ``item`` (made with ``num`` or ``vector``) says."""
    return field(default_factory=dict, metadata={"max_items": max_items, "item": dict(item.metadata)})


# ---------------------------------------------------------------------------------------------------- YAML data
def unwrap_optional(t):
    if typing.get_origin(t) is typing.Union:
        args = [a for a in typing.get_args(t) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return t, False


def type_name(t) -> str:
    """'a number', 'a list of numbers', 'a section', ... for a schema type."""
    t, optional = unwrap_optional(t)
    origin = typing.get_origin(t)
    if dataclasses.is_dataclass(t):
        name = "a section"
    elif origin in (list, dict):
        item = typing.get_args(t)[-1]
        what = "sections" if dataclasses.is_dataclass(item) else f"{type_name(item).split(' ', 1)[1]}s"
        name = f"a list of {what}" if origin is list else f"a mapping of names to {what}"
    else:
        name = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}.get(t, str(t))
    return name + (" or null" if optional else "")


def typed_value(value, t, path: str):
    """Parsed YAML ``value`` as the schema type ``t`` (sections stay mappings, their keys checked); ConfigError naming
    ``path`` if it is not one. Numbers given as strings (YAML 1.1 reads 1e-8 so) are converted."""
    t, optional = unwrap_optional(t)
    origin = typing.get_origin(t)
    if value is None:
        if optional:
            return None
    elif t is bool:
        if isinstance(value, bool):
            return value
    elif t is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
    elif t is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):
            try:
                return float(value)
            except ValueError:
                pass
    elif t is str:
        if isinstance(value, str):
            return value
    elif origin is list:
        if isinstance(value, list):
            (item,) = typing.get_args(t)
            return [typed_value(v, item, f"{path}[{i}]") for i, v in enumerate(value)]
    elif origin is dict:
        if isinstance(value, dict):
            item = typing.get_args(t)[1]
            return {str(k): typed_value(v, item, join(path, str(k))) for k, v in value.items()}
    elif dataclasses.is_dataclass(t):
        if isinstance(value, dict):
            return section_data(t, value, path)
    raise ConfigError(f"{path or 'the file'}: expected {type_name(t)}, got {_show(value)}")


# fields that moved: their old YAML path -> the new one (an old file's error says where the field is now)
MOVED_FIELDS = {"pg.dt": "controller.period"}


def section_data(cls, data: dict, path: str = "") -> dict:
    """A mapping for the section ``cls``: unknown keys and ill-typed values are ConfigErrors naming their path."""
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    out = {}
    for key, value in data.items():
        if key not in hints or key not in names:
            where = join(path, str(key))
            moved = f" (it is {MOVED_FIELDS[where]} now)" if where in MOVED_FIELDS else ""
            raise ConfigError(f"{where}: unknown field{moved}; {path or 'the top level'} has {names}")
        out[key] = typed_value(value, hints[key], join(path, key))
    return out


# ---------------------------------------------------------------------------------------------------- validation
def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_number(path: str, v, rng: Range, integer_only: bool = False) -> None:
    if integer_only:
        require(isinstance(v, int) and not isinstance(v, bool) and rng.contains(v), path,
                f"must be an integer in {rng.describe()}", v)
        return
    require(_is_number(v) and rng.contains(float(v)), path, f"must be a finite number in {rng.describe()}", v)


def _check_vector(path: str, v, meta: dict) -> None:
    if v is None and meta.get("optional"):
        return
    n = meta["length"]
    require(isinstance(v, list) and len(v) == n, path, f"must be a list of {n} numbers", v)
    for i, (x, rng) in enumerate(zip(v, meta["range"])):
        _check_number(f"{path}[{i}]", x, rng)


def _check_rows(path: str, v, meta: dict) -> None:
    lo, hi = meta["min_rows"], meta["max_rows"]
    require(isinstance(v, list) and lo <= len(v) <= hi, path, f"must be a list of {lo} to {hi} rows", v)
    for i, row in enumerate(v):
        q = f"{path}[{i}]"
        require(isinstance(row, list) and len(row) == meta["width"], q, f"must be {meta['width']} numbers", row)
        for j, (x, rng) in enumerate(zip(row, meta["range"])):
            _check_number(f"{q}[{j}]", x, rng)


def _check_value(path: str, value, meta: dict) -> None:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        validate_section(value, path)
    elif "width" in meta:
        _check_rows(path, value, meta)
    elif "length" in meta:
        _check_vector(path, value, meta)
    elif "range" in meta:
        if value is None and meta.get("optional"):
            return
        _check_number(path, value, meta["range"], meta.get("integer", False))
    elif "choices" in meta:
        require(value in meta["choices"], path, f"must be one of {list(meta['choices'])}", value)
    elif "model_ref" in meta:
        if value == "" and meta.get("optional"):
            return
        if isinstance(value, str) and is_model_path(value):
            require(find_model(value) is not None, path, "must name a model file (a path to an existing .yaml file)",
                    value)
        else:
            names, dirs = model_names(), ", ".join(folder_label(d) for d in model_dirs())
            require(find_model(value) is not None, path,
                    f"must name a model file in {dirs} (one of {names}; ${MODEL_PATH_ENV} adds folders) or be a "
                    "path to a .yaml file", value)


def validate_section(obj, path: str = "") -> None:
    """Check every field of the dataclass ``obj`` (see the module docstring), then its ``check(path)``."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        p = join(path, f.name)
        meta = f.metadata
        if "max_items" in meta:
            require(len(value) <= meta["max_items"], p, f"must have at most {meta['max_items']} entries",
                    f"{len(value)} entries")
            items = value.items() if isinstance(value, dict) else enumerate(value)
            for key, item in items:
                q = f"{p}.{key}" if isinstance(value, dict) else f"{p}[{key}]"
                if dataclasses.is_dataclass(item):
                    validate_section(item, q)
                else:
                    _check_value(q, item, meta.get("item", {}))
            continue
        _check_value(p, value, meta)
    check = getattr(obj, "check", None)
    if check is not None:
        check(path)


class Section:
    """Base of the config dataclasses: ``validate(path)`` checks the section as ``validate_section`` says and
    returns it; subclasses add cross-field rules in ``check(path)``."""

    def validate(self, path: str = ""):
        validate_section(self, path)
        return self


def undeclared_numeric_fields(cls, seen=None) -> list[str]:
    """Numeric fields (float, int, list of floats) of ``cls`` and its sub-sections declared without a range: the
    schema's own consistency check (every number has a finite range)."""
    seen = set() if seen is None else seen
    if cls in seen:
        return []
    seen.add(cls)
    out = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        t = hints[f.name]
        args = typing.get_args(t)
        inner = [a for a in args if a is not type(None)]
        leaf = inner[0] if typing.get_origin(t) is typing.Union and inner else t
        origin = typing.get_origin(leaf)
        sub = typing.get_args(leaf)
        if dataclasses.is_dataclass(leaf):
            out += undeclared_numeric_fields(leaf, seen)
        elif origin in (list, dict) and sub and dataclasses.is_dataclass(sub[-1]):
            out += undeclared_numeric_fields(sub[-1], seen)
        elif leaf in (int, float) or (origin in (list, dict) and sub and (sub[-1] is float or
                                                                         typing.get_args(sub[-1])[:1] == (float,))):
            if "range" not in f.metadata and "range" not in f.metadata.get("item", {}):
                out.append(f"{cls.__name__}.{f.name}")
    return out
