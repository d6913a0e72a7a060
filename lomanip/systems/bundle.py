"""Several named output ports that slice one cached computation, and several named inputs read as one vector.

A block whose outputs all come from one computation (a QP solve, a feedback law) declares a hidden ``bundle`` port
computing them together; each named port copies its slice, so the computation runs once per input change.

The named slice ports are Python callbacks (a few microseconds each through pybind, per evaluation). Diagrams wire
from ``BundleTaps`` instead: one C++ ``Demultiplexer`` per block slices its bundle, so a tick pays one Python
callback per block rather than one per signal. The named ports stay for users and tests that evaluate a block alone.

Inputs the other way round: a block that reads many signals per tick declares them with ``declare_inputs`` as one
vector input port, and ``as_block`` puts a C++ ``Multiplexer`` in front of it whose inputs are the block's named
ports: a tick pays one input evaluation (about 1.5 us from Python) per block rather than one per signal.
"""

from __future__ import annotations

from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import Demultiplexer, Multiplexer


def declare_bundle(system: LeafSystem, sizes: dict[str, int], calc, prerequisites,
                   bundle: str = "bundle") -> tuple[dict[str, slice], object]:
    """Declare the output port ``bundle`` (``calc(context, output)`` fills it, laid out as ``sizes`` in order) and one
    output port per entry of ``sizes``. Returns (slices by name, the bundle port); the layout is also kept on the
    system (``bundle_layouts[bundle]``) for ``BundleTaps``. A system may declare several bundles."""
    layout, i = {}, 0
    for name, n in sizes.items():
        layout[name] = slice(i, i + n)
        i += n
    port = system.DeclareVectorOutputPort(bundle, i, calc, prerequisites_of_calc=prerequisites)
    ticket = {port.cache_entry().ticket()}
    for name, n in sizes.items():
        sl = layout[name]

        def slice_calc(context, output, sl=sl):
            output.get_mutable_value()[:] = port.Eval(context)[sl]

        system.DeclareVectorOutputPort(name, n, slice_calc, prerequisites_of_calc=ticket)
    if not hasattr(system, "bundle_layouts"):
        system.bundle_layouts = {}
    system.bundle_layouts[bundle] = dict(layout)
    return layout, port


def declare_inputs(system: LeafSystem, sizes: dict[str, int], name: str = "inputs") -> tuple[dict[str, slice], object]:
    """Declare the vector input port ``name`` carrying the signals of ``sizes`` in order. Returns (slices by signal,
    the port); the layout is also kept on the system (``input_layouts[name]``). ``as_block`` gives the block one
    named input port per signal (a C++ Multiplexer feeding this port): wire and fix the block's inputs there."""
    layout, i = {}, 0
    for signal, n in sizes.items():
        layout[signal] = slice(i, i + n)
        i += n
    port = system.DeclareVectorInputPort(name, i)
    if not hasattr(system, "input_layouts"):
        system.input_layouts = {}
    system.input_layouts[name] = dict(layout)
    return layout, port


class BundleTaps:
    """``taps(system, name)``: the output port to wire ``system``'s signal ``name`` from. For a bundle slice that is
    an output of a ``Demultiplexer`` (added to ``builder`` once per bundle, named ``<system>_<bundle>``) on the
    bundle port; any other port is the system's own."""

    def __init__(self, builder: DiagramBuilder):
        self._builder = builder
        self._demux: dict[str, tuple[Demultiplexer, dict[str, int]]] = {}

    def __call__(self, system, name: str) -> OutputPort:
        for bundle, layout in getattr(system, "bundle_layouts", {}).items():
            if name in layout:
                break
        else:
            return system.GetOutputPort(name)
        key = f"{system.get_name()}_{bundle}"
        if key not in self._demux:
            if self._builder.HasSubsystemNamed(key):  # made by another BundleTaps on this builder
                demux = self._builder.GetSubsystemByName(key)
            else:
                sizes = [sl.stop - sl.start for sl in layout.values()]
                demux = self._builder.AddNamedSystem(key, Demultiplexer(sizes))
                self._builder.Connect(system.GetOutputPort(bundle), demux.get_input_port())
            self._demux[key] = (demux, {n: i for i, n in enumerate(layout)})
        demux, index = self._demux[key]
        return demux.get_output_port(index[name])


def as_block(name: str, system):
    """``system`` as one named block of a diagram: itself when it declares no bundle and no multiplexed inputs,
    otherwise a Diagram named ``name`` holding it, one ``Demultiplexer`` per bundle and one ``Multiplexer`` per
    ``declare_inputs`` port, exporting every named input (multiplexed signals to the multiplexer, other inputs to the
    system) and every named output (bundle slices from the demultiplexer, other outputs from the system) under their
    names. A parent diagram's picture then shows named wires, and a tick still pays one Python callback per bundle
    and one input evaluation per multiplexed port."""
    layouts = getattr(system, "bundle_layouts", {})
    inputs = getattr(system, "input_layouts", {})
    if not layouts and not inputs:
        system.set_name(name)
        return system
    b = DiagramBuilder()
    b.AddNamedSystem(name, system)
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        layout = inputs.get(port.get_name())
        if layout is None:
            b.ExportInput(port, port.get_name())
            continue
        mux = b.AddNamedSystem(f"{port.get_name()}_mux", Multiplexer([sl.stop - sl.start for sl in layout.values()]))
        b.Connect(mux.get_output_port(0), port)
        for j, signal in enumerate(layout):
            b.ExportInput(mux.get_input_port(j), signal)
    tapped = set()
    for bundle, layout in layouts.items():
        demux = b.AddNamedSystem(f"{bundle}_slices", Demultiplexer([sl.stop - sl.start for sl in layout.values()]))
        b.Connect(system.GetOutputPort(bundle), demux.get_input_port())
        for j, signal in enumerate(layout):
            b.ExportOutput(demux.get_output_port(j), signal)
        tapped |= set(layout) | {bundle}
    for i in range(system.num_output_ports()):
        port = system.get_output_port(i)
        if port.get_name() not in tapped:
            b.ExportOutput(port, port.get_name())
    diagram = b.Build()
    diagram.set_name(name)
    return diagram
