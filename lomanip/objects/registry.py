"""The object kinds by name: ``register`` makes a ``ManipulatedObject`` subclass the kind its ``kind`` names,
``make_object`` gives a scenario its object."""

from __future__ import annotations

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
    """The scenario's object (None for ``object.kind: none``); ConfigError for an unknown kind."""
    kind = scenario.object.kind
    if kind == "none":
        return None
    if kind not in KINDS:
        raise ConfigError(f"object.kind: must be one of {['none', *sorted(KINDS)]}, got {kind!r}")
    return KINDS[kind](scenario)
