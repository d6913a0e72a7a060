"""Manipulated objects: one module per kind behind one interface (``ManipulatedObject``), found by the name a
scenario gives in ``object.kind``. The builder, the reference plan and the metrics use the interface only.

A new kind is a subclass registered with ``@register``::

    @register
    class Crate(ManipulatedObject):
        kind = "crate"
        ...

The shipped kinds (``cart``, ``box``, ``bobbin``) register themselves when this package is imported.
"""

from lomanip.objects.base import FollowedObject, ManipulatedObject, ObjectParams, PlantHandles
from lomanip.objects.registry import KINDS, make_object, register
from lomanip.objects import bobbin, box, cart  # noqa: F401 (each registers its kind)

__all__ = ["KINDS", "FollowedObject", "ManipulatedObject", "ObjectParams", "PlantHandles", "make_object", "register"]
