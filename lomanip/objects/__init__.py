"""Manipulated objects: one module per kind behind one interface (``ManipulatedObject``), found by the name a
scenario gives in ``object.kind``. The builder, the reference plan and the metrics use the interface only.

A new kind is a subclass registered with ``@register``::

    @register
    class Crate(ManipulatedObject):
        kind = "crate"
        ...
"""

from __future__ import annotations

from lomanip.config.schema import ConfigError
from lomanip.objects.base import ManipulatedObject, ObjectParams, PlantHandles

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


# the shipped kinds register themselves
from lomanip.objects import bobbin, box, cart  # noqa: E402,F401

__all__ = ["KINDS", "ManipulatedObject", "ObjectParams", "PlantHandles", "make_object", "register"]
