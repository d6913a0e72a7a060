"""Several named output ports that slice one cached computation.

A block whose outputs all come from one computation (a QP solve, a feedback law) declares a hidden ``bundle`` port
computing them together; each named port copies its slice, so the computation runs once per input change.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


def declare_bundle(system: LeafSystem, sizes: dict[str, int], calc, prerequisites) -> tuple[dict[str, slice], object]:
    """Declare the ``bundle`` output port (``calc(context, output)`` fills it, laid out as ``sizes`` in order) and one
    output port per entry of ``sizes``. Returns (slices by name, the bundle port)."""
    layout, i = {}, 0
    for name, n in sizes.items():
        layout[name] = slice(i, i + n)
        i += n
    bundle = system.DeclareVectorOutputPort("bundle", i, calc, prerequisites_of_calc=prerequisites)
    ticket = {bundle.cache_entry().ticket()}
    for name, n in sizes.items():
        sl = layout[name]

        def slice_calc(context, output, sl=sl):
            output.get_mutable_value()[:] = bundle.Eval(context)[sl]

        system.DeclareVectorOutputPort(name, n, slice_calc, prerequisites_of_calc=ticket)
    return layout, bundle
