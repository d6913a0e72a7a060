"""``Block``: one block of the closed loop, its contract stated once.

A block is a LeafSystem that declares, in its constructor, with ``self.declare(...)``:

- ``inputs``: its named vector inputs, {name: size}. With several, they arrive on one vector input port ``inputs`` in
  that order (``as_block`` puts a C++ Multiplexer in front whose inputs are the block's named ports, so a tick pays one
  input evaluation per block); with one, that port is the input itself, under its name;
- ``outputs``: its named vector outputs, {name: size}, computed together by one callback into the output port
  ``outputs`` (``as_block`` slices it with a C++ Demultiplexer into named ports, so a tick pays one Python callback per
  block; each is also a named port of the LeafSystem, for evaluating the block alone); with one, that port is the
  output itself, under its name;
- ``state``: its named discrete state groups, {name: initial values}, one discrete state vector updated every
  ``period`` (a periodic discrete update at t = 0, period, ...);
- ``depends``: what the outputs are computed from (``"inputs"``, ``"state"``, ``"time"``): their cache's
  prerequisites, whether the block has direct feedthrough, and what ``calc`` sees (an input it does not depend on is
  not evaluated: ``u`` or ``x`` is then None);

and as class attributes ``LOGGED`` / ``LOGGED_FULL``: the outputs every run logs and those ``sim.log: full`` adds
(``lomanip.diagram.blocks``). Its docstring names the paper's equations it computes.

Its callbacks see its signals by name, never by position:

- ``calc(self, context, u, x, y)``: fill the outputs ``y`` (``y.zmp_command = (zx, zy)``) from the inputs ``u``
  (``u.contact_phase``) and the state ``x`` (``x.integral``);
- ``update(self, context, u, x, x_next)``: set the state ``x_next`` (which starts as ``x``) of the next tick.

A view is a list of Python floats (``views="floats"``, the default: a tick's few hundred operations on 3-vectors cost
less as floats than as numpy calls) or a numpy vector (``"array"``: large vectors, matrix products, Drake calls;
``view.array`` is the whole vector), chosen per part: ``views={"inputs": "array"}``. A signal of size 1 reads as a
number, any other as a list (or plain numpy) slice; writing one takes a sequence of its size or a number (the whole
signal), anything else raises naming it. A list view's slice is a copy: write a signal whole (``y.com = (x, y, z)``),
not item by item. Outputs a ``calc`` leaves unwritten are NaN. ``self.outputs_of(context)`` views this tick's outputs, for
an update that keeps part of them.

Every Python callback that runs a block in a diagram is one of the base's dispatchers (``_calc_cb``, ``_update_cb``,
``_abstract_cb``; the named slice ports of a bundle, for evaluating a block alone, copy it), looked up at each call,
so timing (``lomanip.timing``) and the replay of callbacks measure any block, a user's too, by the block's name (the
system's path in the diagram). Abstract ports are declared with ``declare(abstract_inputs=..., abstract_outputs=...)``.
"""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Demultiplexer, Multiplexer

VIEWS = ("floats", "array")


def layout_of(sizes: dict) -> dict[str, slice]:
    """{name: slice} of signals laid out one after another in the order of ``sizes``."""
    out, i = {}, 0
    for name, n in sizes.items():
        out[name] = slice(i, i + int(n))
        i += int(n)
    return out


def _list_setter(name: str, sl: slice, owner: str):
    n = sl.stop - sl.start

    def set_signal(self, value):
        try:
            given = len(value)
        except TypeError:  # a number: the whole signal
            self[sl] = [value] * n
            return
        if given != n:
            raise ValueError(f"{owner}.{name}: {given} values for a signal of size {n}")
        self[sl] = value

    return set_signal


def _array_property(name: str, sl: slice, owner: str, doc: str) -> property:
    key = sl.start if sl.stop - sl.start == 1 else sl
    n = sl.stop - sl.start

    def get(self):
        return self.array[key]

    def set_(self, value):
        try:
            self.array[sl] = value  # a number (the whole signal), or a sequence of its size
        except ValueError:
            raise ValueError(f"{owner}.{name}: {np.shape(value)} values for a signal of size {n}") from None

    return property(get, set_, doc=doc)


class ArrayView:
    """A named view of a numpy vector: each signal an attribute (a view of its slice, or a number for size 1);
    ``array`` is the whole vector."""

    __slots__ = ("array",)

    def __init__(self, array):
        self.array = array


def view_classes(owner: str, part: str, layout: dict[str, slice]) -> dict[str, type]:
    """The view types of one part of a block's contract: {"floats": a list subclass (reading a signal is a C-level
    item lookup: a float or a list slice), "array": an ``ArrayView`` (a plain numpy slice)}, one property per
    signal."""
    floats, arrays = {}, {}
    for name, sl in layout.items():
        if hasattr(list, name) or hasattr(ArrayView, name):
            raise ValueError(f"{owner}: the {part} signal name {name!r} is taken by the view's own attributes")
        doc = f"{owner} {part} {name!r} [{sl.start}:{sl.stop}]"
        get = itemgetter(sl.start) if sl.stop - sl.start == 1 else itemgetter(sl)
        floats[name] = property(get, _list_setter(name, sl, owner), doc=doc)
        arrays[name] = _array_property(name, sl, owner, doc)
    title = "".join(p.capitalize() for p in f"{owner}_{part}".split("_"))
    return {"floats": type(f"{title}Floats", (list,), {"__slots__": (), **floats}),
            "array": type(f"{title}Array", (ArrayView,), {"__slots__": (), **arrays})}


class Block(LeafSystem):
    """Base of the closed loop's Python blocks (see the module docstring)."""

    LOGGED: tuple[str, ...] = ()
    LOGGED_FULL: tuple[str, ...] = ()

    def declare(self, inputs: dict | None = None, outputs: dict | None = None, state: dict | None = None,
                period: float | None = None, depends=("inputs", "state"), update_reads=("inputs", "state"),
                views: dict | None = None, abstract_inputs: dict | None = None,
                abstract_outputs: dict | None = None) -> None:
        """Declare the block's ports, state and update (see the module docstring). ``state``: {name: its initial
        values (a sequence), or an int: that many zeros}. ``update_reads``: what ``update`` sees (``"inputs"``,
        ``"state"``; an update that keeps this tick's outputs reads ``self.outputs_of`` and needs neither).
        ``abstract_inputs``: {name: a model value} (read with ``self.abstract_inputs[name].Eval(context)``);
        ``abstract_outputs``: {name: a function making a model value}, filled by ``calc_abstract(context, name,
        value)``, computed from what ``depends`` names."""
        owner = type(self).__name__
        views = {"inputs": "floats", "state": "floats", "outputs": "floats", **(views or {})}
        bad = {k: v for k, v in views.items() if v not in VIEWS or k not in ("inputs", "state", "outputs")}
        if bad:
            raise ValueError(f"{owner}: views must map inputs/state/outputs to one of {VIEWS}, got {bad}")
        unknown = [d for d in (*depends, *update_reads) if d not in ("inputs", "state", "time")]
        if unknown:
            raise ValueError(f"{owner}: depends and update_reads name 'inputs', 'state' or 'time', got {unknown}")
        self._floats = {part: views[part] == "floats" for part in ("inputs", "state", "outputs")}
        initial = {k: np.zeros(v) if isinstance(v, int) else np.asarray(v, dtype=float).ravel()
                   for k, v in (state or {}).items()}
        empty = [k for k, v in initial.items() if v.size == 0]
        if empty:
            raise ValueError(f"{owner}: state groups {empty} are empty (give a size >= 1 or initial values)")
        if (outputs and type(self).calc is Block.calc) or (initial and type(self).update is Block.update) or (
                abstract_outputs and type(self).calc_abstract is Block.calc_abstract):
            raise TypeError(f"{owner}: a block with outputs needs calc, with state update, with abstract outputs "
                            "calc_abstract")
        if period is not None and not initial:
            raise ValueError(f"{owner}: a period is the period of a state's update: this block has no state")
        self.input_sizes = {k: int(n) for k, n in (inputs or {}).items()}
        self.output_sizes = {k: int(n) for k, n in (outputs or {}).items()}
        self.state_sizes = {k: v.size for k, v in initial.items()}
        self.input_layout = layout_of(self.input_sizes)
        self.output_layout = layout_of(self.output_sizes)
        self.state_layout = layout_of(self.state_sizes)
        self._U = view_classes(owner, "inputs", self.input_layout)[views["inputs"]]
        self._Y = view_classes(owner, "outputs", self.output_layout)[views["outputs"]]
        self._X = view_classes(owner, "state", self.state_layout)[views["state"]]
        self._blank_outputs = [math.nan] * sum(self.output_sizes.values())
        # calc (update) sees only what it depends on (reads): an input evaluated needlessly pulls upstream blocks
        self._calc_reads = {part: part in depends for part in ("inputs", "state")}
        self._update_reads_inputs = "inputs" in update_reads
        self._declare_input_ports(abstract_inputs or {})
        self._declare_state(initial, period, owner)
        self._declare_outputs(depends, abstract_outputs or {})

    def _declare_input_ports(self, abstract: dict) -> None:
        """One vector input port (its signal's, or the multiplexed ``inputs``) and the abstract ones."""
        self._input_port = None
        if len(self.input_sizes) == 1:
            (name, n), = self.input_sizes.items()
            self._input_port = self.DeclareVectorInputPort(name, n)
        elif self.input_sizes:
            self._input_port = self.DeclareVectorInputPort("inputs", sum(self.input_sizes.values()))
        self.abstract_inputs = {name: self.DeclareAbstractInputPort(name, model) for name, model in abstract.items()}

    def _declare_state(self, initial: dict, period: float | None, owner: str) -> None:
        """The state groups as one discrete state vector, and its periodic update."""
        self._state_index = None
        if initial:
            if period is None or not period > 0.0:
                raise ValueError(f"{owner}: a block with state needs a period > 0, got {period}")
            self._state_index = self.DeclareDiscreteState(BasicVector(np.concatenate(list(initial.values()))))
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, lambda c, s: self._update_cb(c, s))

    def _declare_outputs(self, depends, abstract: dict) -> None:
        """One vector output port (its signal's, or the bundle ``outputs`` with a named slice port per signal, for
        evaluating the block alone) and the abstract ones, computed from what ``depends`` names."""
        tickets = set()
        if "inputs" in depends:
            tickets.add(self.all_input_ports_ticket())
        if "state" in depends and self._state_index is not None:
            tickets.add(self.discrete_state_ticket(self._state_index))
        if "time" in depends:
            tickets.add(self.time_ticket())
        tickets = tickets or {self.nothing_ticket()}  # outputs that depend on nothing: constants
        # the dispatchers are looked up at each call (timing may wrap them after the block is made)
        self._bundle = None
        if len(self.output_sizes) == 1:
            (name, n), = self.output_sizes.items()
            self._bundle = self.DeclareVectorOutputPort(name, n, lambda c, o: self._calc_cb(c, o),
                                                        prerequisites_of_calc=tickets)
        elif self.output_sizes:
            self._bundle = self.DeclareVectorOutputPort("outputs", len(self._blank_outputs),
                                                        lambda c, o: self._calc_cb(c, o), prerequisites_of_calc=tickets)
            bundle = {self._bundle.cache_entry().ticket()}
            for name, sl in self.output_layout.items():
                self.DeclareVectorOutputPort(name, sl.stop - sl.start, self._slice_calc(sl),
                                             prerequisites_of_calc=bundle)
        for name, alloc in abstract.items():
            self.DeclareAbstractOutputPort(name, alloc, lambda c, v, name=name: self._abstract_cb(c, name, v),
                                           prerequisites_of_calc=tickets)

    # ------------------------------------------------------------------ what the subclasses override
    def calc(self, context, u, x, y) -> None:
        """Fill the outputs ``y`` from the inputs ``u`` and the state ``x``."""
        raise NotImplementedError(f"{type(self).__name__} declares outputs but no calc")

    def update(self, context, u, x, x_next) -> None:
        """Set ``x_next``, the state of the next tick (it starts as ``x``)."""
        raise NotImplementedError(f"{type(self).__name__} declares state but no update")

    def calc_abstract(self, context, name: str, value) -> None:
        """Fill the abstract output ``name`` (e.g. a list of spatial forces) into ``value``."""
        raise NotImplementedError(f"{type(self).__name__} declares an abstract output but no calc_abstract")

    # ------------------------------------------------------------------ views
    def input_view(self, context):
        """The inputs of ``context`` as the block's input view (None for a block without vector inputs)."""
        if self._input_port is None:
            return None
        v = self._input_port.Eval(context)
        return self._U(v.tolist()) if self._floats["inputs"] else self._U(v)

    def state_view(self, context):
        """The state of ``context`` as the block's state view (None for a block without state)."""
        if self._state_index is None:
            return None
        v = context.get_discrete_state(self._state_index).get_value()
        return self._X(v.tolist()) if self._floats["state"] else self._X(v)

    def outputs_of(self, context):
        """This tick's outputs (evaluated, cached) as the block's output view."""
        v = self._bundle.Eval(context)
        return self._Y(v.tolist()) if self._floats["outputs"] else self._Y(v)

    # ------------------------------------------------------------------ the dispatchers Drake calls
    def _calc_cb(self, context, output) -> None:
        reads = self._calc_reads
        u = self.input_view(context) if reads["inputs"] else None
        x = self.state_view(context) if reads["state"] else None
        if self._floats["outputs"]:
            y = self._Y(self._blank_outputs)
            self.calc(context, u, x, y)
            output.get_mutable_value()[:] = y
        else:
            out = output.get_mutable_value()
            out[:] = math.nan
            self.calc(context, u, x, self._Y(out))

    def _update_cb(self, context, discrete_state) -> None:
        x = self.state_view(context)
        u = self.input_view(context) if self._update_reads_inputs else None
        target = discrete_state.get_mutable_vector(self._state_index).get_mutable_value()
        if self._floats["state"]:
            x_next = self._X(x)
            self.update(context, u, x, x_next)
            target[:] = x_next
        else:
            target[:] = x.array
            self.update(context, u, x, self._X(target))

    def _abstract_cb(self, context, name: str, value) -> None:
        self.calc_abstract(context, name, value)

    def _slice_calc(self, sl: slice):
        bundle = self._bundle

        def calc(context, output):
            output.get_mutable_value()[:] = bundle.Eval(context)[sl]

        return calc


# ---------------------------------------------------------------------------------------------------- faces
def multiplexed_inputs(system) -> dict[str, slice]:
    """The signals a system's multiplexed ``inputs`` port carries ({} when it has none)."""
    sizes = getattr(system, "input_sizes", {})
    return getattr(system, "input_layout", {}) if len(sizes) > 1 else {}


def bundled_outputs(system) -> dict[str, slice]:
    """The signals a system's ``outputs`` bundle carries ({} when it has none)."""
    sizes = getattr(system, "output_sizes", {})
    return getattr(system, "output_layout", {}) if len(sizes) > 1 else {}


def as_block(name: str, system):
    """``system`` as one named block of a diagram, its face: itself (named ``name``) when it has no multiplexed
    inputs and no output bundle, otherwise a Diagram named ``name`` holding it, a ``Multiplexer`` in front of its
    ``inputs`` and a ``Demultiplexer`` behind its ``outputs``, exporting every signal under its name (multiplexed
    inputs to the multiplexer, other inputs to the system; bundled outputs from the demultiplexer, other outputs from
    the system). A parent diagram's picture then shows named wires, and a tick still pays one input evaluation and
    one Python callback per block."""
    inputs, outputs = multiplexed_inputs(system), bundled_outputs(system)
    if not inputs and not outputs:
        system.set_name(name)
        return system
    b = DiagramBuilder()
    b.AddNamedSystem(name, system)
    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if not (inputs and port.get_name() == "inputs"):
            b.ExportInput(port, port.get_name())
            continue
        mux = b.AddNamedSystem("inputs_mux", Multiplexer([sl.stop - sl.start for sl in inputs.values()]))
        b.Connect(mux.get_output_port(0), port)
        for j, signal in enumerate(inputs):
            b.ExportInput(mux.get_input_port(j), signal)
    if outputs:
        demux = b.AddNamedSystem("outputs_slices", Demultiplexer([sl.stop - sl.start for sl in outputs.values()]))
        b.Connect(system.GetOutputPort("outputs"), demux.get_input_port())
        for j, signal in enumerate(outputs):
            b.ExportOutput(demux.get_output_port(j), signal)
    for i in range(system.num_output_ports()):
        port = system.get_output_port(i)
        if not outputs or (port.get_name() not in outputs and port.get_name() != "outputs"):
            b.ExportOutput(port, port.get_name())
    diagram = b.Build()
    diagram.set_name(name)
    return diagram
