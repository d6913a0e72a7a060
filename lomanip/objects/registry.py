"""The object kinds by name: ``register`` makes a ``ManipulatedObject`` subclass the kind its ``kind`` names,
``make_object`` gives a scenario its object."""

from __future__ import annotations

from lomanip.config.objects import ObjectConfig, changed_fields
from lomanip.config.schema import ConfigError
from lomanip.objects.base import ManipulatedObject

KINDS: dict[str, type[ManipulatedObject]] = {}


def register(cls: type[ManipulatedObject]) -> type[ManipulatedObject]:
    """Make ``cls`` the kind named ``cls.kind``."""
    if not cls.kind or cls.kind == "none":
        raise ValueError(f"{cls.__name__}.kind must be a name other than 'none'")
    KINDS[cls.kind] = cls
    return cls


def make_object(scenario) -> ManipulatedObject | None:
    """The scenario's object, its physics checked (None for ``object.kind: none``, which takes no other object
    field); ConfigError for an unknown kind or a field nothing uses."""
    kind = scenario.object.kind
    if kind == "none":
        given = changed_fields(scenario.object, ObjectConfig(), "object")
        if given:
            raise ConfigError(f"{given[0]}: there is no object to use it (object.kind is 'none'; one of "
                              f"{sorted(KINDS)})")
        return None
    if kind not in KINDS:
        raise ConfigError(f"object.kind: must be one of {['none', *sorted(KINDS)]}, got {kind!r}")
    obj = KINDS[kind](scenario)
    obj.check_physics()
    return obj
