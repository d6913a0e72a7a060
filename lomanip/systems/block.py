"""``Block``: one block of the closed loop, its contract stated once.

A block is a LeafSystem that declares, in its constructor, with ``self.declare(...)``:

- ``inputs``: its named vector inputs, {name: size}. With several, they arrive on one vector input port ``inputs`` in
  that order (``as_block`` puts a C++ Multiplexer in front whose inputs are the block's named ports, so a tick pays one
  input evaluation per block); with one, that port is the input itself, under its name;
- ``outputs``: its named vector outputs, {name: size}, computed together by one callback into the output port
  ``outputs`` (``as_block`` slices it with a C++ Demultiplexer into named ports, so a tick pays one Python callback per
  block; each is also a named port of the LeafSystem, for evaluating the block alone); with one, that port is the
  output itself, under its name;
- ``groups``: further outputs, {group: {name: size}}, each group computed apart by ``calc_<group>`` into a bundle
  port named by the group (large signals with few readers: a Demultiplexer copies its whole bundle per signal);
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
signal). A list view's slice is a copy: write a signal whole (``y.com = (x, y, z)``), not item by item. A block's
first tick writes through checked views: a signal written with the wrong size, or one its ``calc`` leaves unwritten,
is an error naming it; the ticks after write by bare slice assignments. ``self.outputs_of(context)`` views this
tick's outputs, for an update that keeps part of them.

Every Python callback that runs a block in a diagram is one of the base's dispatchers (an output group's, the state
update's, an abstract output's; the named slice ports of a bundle, for evaluating a block alone, copy it), made when
the block is: the hot ones generated for the block, with only the reads it needs and what it calls looked up once.
``Block.wrap_dispatcher`` wraps them as they are made, so timing (``lomanip.timing``) and the replay of callbacks,
active while the blocks are made, measure any block, a user's too, by the block's name (the system's path in the
diagram). Abstract ports are declared with ``declare(abstract_inputs=..., abstract_outputs=...)``.
"""

from __future__ import annotations

import hashlib
import keyword
import linecache
import math
import numbers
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


def _checked_list_setter(name: str, sl: slice, owner: str):
    n = sl.stop - sl.start

    def set_signal(self, value):
        try:
            given = len(value)
        except TypeError:  # a number: the whole signal
            self[sl] = [value] * n
            return
        if given != n:
            raise ValueError(f"{owner}.{name}: {given} values for a signal of size {n}")
        self[sl] = value if n > 1 else [value[0]]

    return set_signal


def _fast_accessors(layout: dict[str, slice]) -> dict[str, tuple]:
    """{signal: (a float view's setter, an array view's getter, its setter)} of bare slice operations, each its own
    function (Python's specialising interpreter then sees one kind of value at each site, as at a block's generated
    dispatchers), made together by one ``exec`` per layout."""
    keys = [sl.start if sl.stop - sl.start == 1 else sl for sl in layout.values()]
    lines = [f"def make({', '.join(f'k{k}, s{k}' for k in range(len(keys)))}):", "    out = {}"]
    for k in range(len(keys)):
        lines += [f"    def list_set_{k}(self, value): self[k{k}] = value",
                  f"    def array_get_{k}(self): return self[0][k{k}]",
                  f"    def array_set_{k}(self, value): self[0][s{k}] = value",
                  f"    out[{k}] = (list_set_{k}, array_get_{k}, array_set_{k})"]
    scope: dict = {}
    exec(compile("\n".join(lines + ["    return out"]), "<view accessors>", "exec"), scope)  # noqa: S102
    made = scope["make"](*(v for key, sl in zip(keys, layout.values()) for v in (key, sl)))
    return {name: made[k] for k, name in enumerate(layout)}


def _checked_array_setter(name: str, sl: slice, owner: str):
    n = sl.stop - sl.start

    def set_checked(self, value):
        try:
            self[0][sl] = value  # a number (the whole signal), or a sequence of its size
        except ValueError:
            raise ValueError(f"{owner}.{name}: {np.shape(value)} values for a signal of size {n}") from None

    return set_checked


class ArrayView(list):
    """A named view of a numpy vector: each signal an attribute (a view of its slice, or a number for size 1);
    ``array`` is the whole vector (the view is the one-item list that holds it: made at C speed)."""

    __slots__ = ()
    array = property(itemgetter(0), doc="the whole vector")


def view_classes(owner: str, part: str, layout: dict[str, slice], checked: bool = True) -> dict[str, type]:
    """The view types of one part of a block's contract: {"floats": a list subclass (reading a signal is a C-level
    item lookup: a float or a list slice), "array": an ``ArrayView`` (a plain numpy slice)}, one property per
    signal. ``checked``: writing a signal checks its size and names it (a block's first tick); otherwise it is a
    bare slice assignment (the ticks after)."""
    floats, arrays = {}, {}
    fast = {} if checked else _fast_accessors(layout)
    for name, sl in layout.items():
        if hasattr(list, name) or hasattr(ArrayView, name):
            raise ValueError(f"{owner}: the {part} signal name {name!r} is taken by the view's own attributes")
        doc = f"{owner} {part} {name!r} [{sl.start}:{sl.stop}]"
        get = itemgetter(sl.start) if sl.stop - sl.start == 1 else itemgetter(sl)
        if checked:
            floats[name] = property(get, _checked_list_setter(name, sl, owner), doc=doc)
            key = sl.start if sl.stop - sl.start == 1 else sl
            arrays[name] = property(lambda self, key=key: self[0][key], _checked_array_setter(name, sl, owner),
                                    doc=doc)
        else:
            list_set, array_get, array_set = fast[name]
            floats[name] = property(get, list_set, doc=doc)
            arrays[name] = property(array_get, array_set, doc=doc)
    title = "".join(p.capitalize() for p in f"{owner}_{part}".split("_"))
    return {"floats": type(f"{title}Floats", (list,), {"__slots__": (), **floats}),
            "array": type(f"{title}Array", (ArrayView,), {"__slots__": (), **arrays})}


def output_namespace(owner: str, part: str, layout: dict[str, slice]):
    """(class, items, diagnose) of a float output group: an instance ``y`` takes each signal as an attribute (a
    C-level slot write; a size-1 signal a number), ``items`` is the expression that lists the group's values in
    order from ``y`` (``*y.com, y.kappa, ...``: the block's generated callback builds ``[items]``), ``diagnose(y)``
    says which signal is unwritten or of the wrong size."""
    bad = [name for name in layout if not name.isidentifier() or keyword.iskeyword(name)]
    if bad:
        raise ValueError(f"{owner}: output signal names must be Python identifiers, got {bad}")
    title = "".join(p.capitalize() for p in f"{owner}_{part}".split("_"))
    cls = type(f"{title}Outputs", (), {"__slots__": tuple(layout)})
    items = ", ".join(f"y.{n}" if sl.stop - sl.start == 1 else f"*y.{n}" for n, sl in layout.items())

    def diagnose(ns) -> str:
        unwritten = [name for name in layout if not hasattr(ns, name)]
        if unwritten:
            return f"{owner}: its calc left the outputs {unwritten} unwritten"
        wrong = []
        for name, sl in layout.items():
            value, n = getattr(ns, name), sl.stop - sl.start
            if n == 1 and not isinstance(value, numbers.Real):
                wrong.append(f"{name} (a {type(value).__name__} for a number)")
            elif n > 1 and len(value) != n:
                wrong.append(f"{name} ({len(value)} values for {n})")
        return f"{owner}: outputs written with the wrong size: {wrong or 'values that are not numbers'}"

    return cls, items, diagnose


def _unwritten(values, layout: dict[str, slice]) -> list[str]:
    """The signals of ``layout`` that still hold NaN in ``values``."""
    return [name for name, sl in layout.items() if any(v != v for v in values[sl])]


MAIN = "outputs"  # the name of a block's main output group (its bundle port when it has several signals)


class Block(LeafSystem):
    """Base of the closed loop's Python blocks (see the module docstring)."""

    LOGGED: tuple[str, ...] = ()
    LOGGED_FULL: tuple[str, ...] = ()

    def declare(self, inputs: dict | None = None, outputs: dict | None = None, state: dict | None = None,
                period: float | None = None, depends=("inputs", "state"), update_reads=("inputs", "state"),
                views: dict | None = None, groups: dict | None = None, abstract_inputs: dict | None = None,
                abstract_outputs: dict | None = None) -> None:
        """Declare the block's ports, state and update (see the module docstring). ``state``: {name: its initial
        values (a sequence), or an int: that many zeros}. ``update_reads``: what ``update`` sees (``"inputs"``,
        ``"state"``; an update that keeps this tick's outputs reads ``self.outputs_of`` and needs no inputs).
        ``groups``: {group: {name: size}}, outputs computed apart from the main ones, each by ``calc_<group>(context,
        u, x, y)`` into a bundle of its own (outputs of different sizes and consumers: a face's Demultiplexer copies
        its whole bundle for each signal it hands out). ``abstract_inputs``: {name: a model value} (read with
        ``self.abstract_inputs[name].Eval(context)``); ``abstract_outputs``: {name: a function making a model
        value}, filled by ``calc_abstract(context, name, value)``. Every output is computed from what ``depends``
        names."""
        owner = type(self).__name__
        views = {"inputs": "floats", "state": "floats", "outputs": "floats", **(views or {})}
        initial = {k: np.zeros(v) if isinstance(v, int) else np.asarray(v, dtype=float).ravel()
                   for k, v in (state or {}).items()}
        self.output_groups = {group: {k: int(n) for k, n in sizes.items()}
                              for group, sizes in {MAIN: outputs or {}, **(groups or {})}.items() if sizes}
        self._check_contract(owner, views, (*depends, *update_reads), initial, period, bool(abstract_outputs))
        self.input_sizes = {k: int(n) for k, n in (inputs or {}).items()}
        self.output_sizes = {n: size for sizes in self.output_groups.values() for n, size in sizes.items()}
        self.state_sizes = {k: v.size for k, v in initial.items()}
        self.input_layout = layout_of(self.input_sizes)
        self.output_layouts = {group: layout_of(sizes) for group, sizes in self.output_groups.items()}
        self.state_layout = layout_of(self.state_sizes)
        self._make_views(owner, views, bool(initial))
        # calc (update) sees only what it depends on (reads): an input evaluated needlessly pulls upstream blocks (a
        # block with abstract inputs alone reads them itself)
        self._calc_u = "inputs" in depends and bool(self.input_sizes)
        self._calc_x = "state" in depends and bool(initial)
        self._update_u = "inputs" in update_reads and bool(self.input_sizes)
        self._declare_input_ports(abstract_inputs or {})
        self._declare_state(initial, period, owner)
        self._declare_outputs(depends, abstract_outputs or {})

    def _check_contract(self, owner: str, views: dict, reads, initial: dict, period, abstract_outputs: bool) -> None:
        """Refuse a contract that cannot run: unknown views or dependencies, empty state groups, a callback it
        needs and lacks, a period without state, a signal in two output groups."""
        bad = {k: v for k, v in views.items() if v not in VIEWS or k not in ("inputs", "state", "outputs")}
        if bad:
            raise ValueError(f"{owner}: views must map inputs/state/outputs to one of {VIEWS}, got {bad}")
        unknown = [d for d in reads if d not in ("inputs", "state", "time")]
        if unknown:
            raise ValueError(f"{owner}: depends and update_reads name 'inputs', 'state' or 'time', got {unknown}")
        empty = [k for k, v in initial.items() if v.size == 0]
        if empty:
            raise ValueError(f"{owner}: state groups {empty} are empty (give a size >= 1 or initial values)")
        missing = [("calc" if g == MAIN else f"calc_{g}") for g in self.output_groups
                   if getattr(type(self), "calc" if g == MAIN else f"calc_{g}", Block.calc) is Block.calc]
        missing += ["update"] if initial and type(self).update is Block.update else []
        missing += ["calc_abstract"] if abstract_outputs and type(self).calc_abstract is Block.calc_abstract else []
        if missing:
            raise TypeError(f"{owner}: its contract needs {missing}")
        if period is not None and not initial:
            raise ValueError(f"{owner}: a period is the period of a state's update: this block has no state")
        names = [n for sizes in self.output_groups.values() for n in sizes]
        if len(set(names)) != len(names):
            raise ValueError(f"{owner}: an output signal is in two groups: {names}")

    def _make_views(self, owner: str, views: dict, has_state: bool) -> None:
        """The view types of the inputs, the state and each output group: a block's first tick writes through
        checked ones (sizes, names, every signal written), the ticks after through bare slice assignments."""
        u_kind, x_kind, y_kind = views["inputs"], views["state"], views["outputs"]
        self._U = view_classes(owner, "inputs", self.input_layout, checked=False)[u_kind]
        self._X = view_classes(owner, "state", self.state_layout, checked=False)[x_kind]
        self._X_checked = view_classes(owner, "state", self.state_layout)[x_kind]
        self._groups = {}  # group -> (its calc, the view a calc writes (array) or reads back (floats))
        self._namespaces = {}  # float groups: group -> (the namespace a calc writes, its values, its diagnosis)
        for group, layout in self.output_layouts.items():
            calc = getattr(self, "calc" if group == MAIN else f"calc_{group}")
            self._groups[group] = (calc, view_classes(owner, group, layout, checked=False)[y_kind])
            if y_kind == "floats":
                self._namespaces[group] = output_namespace(owner, group, layout)
        # a float group's namespace checks every tick; an array group's first tick and the first update go through
        # checked views
        self._first = (set() if y_kind == "floats" else set(self.output_groups)) | ({"update"} if has_state else set())
        self._u_floats, self._x_floats, self._y_floats = (k == "floats" for k in (u_kind, x_kind, y_kind))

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
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._dispatcher("update", self._update_dispatcher()))

    def _declare_outputs(self, depends, abstract: dict) -> None:
        """Per output group one vector output port (its signal's, or the group's bundle, named by the group, with a
        named slice port per signal for evaluating the block alone) and the abstract ones, computed from what
        ``depends`` names."""
        tickets = set()
        if "inputs" in depends:
            tickets.add(self.all_input_ports_ticket())
        if "state" in depends and self._state_index is not None:
            tickets.add(self.discrete_state_ticket(self._state_index))
        if "time" in depends:
            tickets.add(self.time_ticket())
        tickets = tickets or {self.nothing_ticket()}  # outputs that depend on nothing: constants
        self._bundles = {}
        for group, layout in self.output_layouts.items():
            size = sum(self.output_groups[group].values())
            port_name = next(iter(layout)) if len(layout) == 1 else group
            calc = self._dispatcher(f"calc {group}", self._calc_dispatcher(group))
            port = self.DeclareVectorOutputPort(port_name, size, calc, prerequisites_of_calc=tickets)
            self._bundles[group] = port
            if len(layout) > 1:
                bundle = {port.cache_entry().ticket()}
                for name, sl in layout.items():
                    self.DeclareVectorOutputPort(name, sl.stop - sl.start, self._slice_calc(port, sl),
                                                 prerequisites_of_calc=bundle)
        for name, alloc in abstract.items():
            calc = self._dispatcher(f"abstract {name}", self._abstract_dispatcher(name))
            self.DeclareAbstractOutputPort(name, alloc, calc, prerequisites_of_calc=tickets)

    def span(self, layout: dict[str, slice], first: str, last: str) -> slice:
        """The slice from signal ``first`` to signal ``last`` of ``layout`` (``self.input_layout``, a group's
        ``self.output_layouts[group]``, ``self.state_layout``), which must follow one another: one array operation
        for several signals laid out together (the left and right foot's, say)."""
        names = list(layout)
        inside = names[names.index(first) : names.index(last) + 1]
        if not inside or any(layout[a].stop != layout[b].start for a, b in zip(inside, inside[1:])):
            raise ValueError(f"{type(self).__name__}: the signals {first!r} to {last!r} are not laid out together")
        return slice(layout[first].start, layout[last].stop)

    # ------------------------------------------------------------------ what the subclasses override
    def calc(self, context, u, x, y) -> None:
        """Fill the outputs ``y`` from the inputs ``u`` and the state ``x`` (``calc_<group>`` likewise for another
        output group's)."""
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
        return self._U(v.tolist()) if self._u_floats else self._U((v,))

    def state_view(self, context):
        """The state of ``context`` as the block's state view (None for a block without state)."""
        if self._state_index is None:
            return None
        v = context.get_discrete_state(self._state_index).get_value()
        return self._X(v.tolist()) if self._x_floats else self._X((v,))

    def outputs_of(self, context, group: str = MAIN):
        """This tick's outputs of ``group`` (evaluated, cached) as the block's output view."""
        v = self._bundles[group].Eval(context)
        Y = self._groups[group][1]
        return Y(v.tolist()) if self._y_floats else Y((v,))

    # ------------------------------------------------------------------ the dispatchers Drake calls
    # ``wrap_dispatcher``: None, or a function (block, kind, dispatcher) -> the dispatcher Drake is given, applied when
    # a block is made (lomanip.timing sets it while it measures)
    wrap_dispatcher = None

    def _dispatcher(self, kind: str, fn):
        hook = Block.wrap_dispatcher
        return fn if hook is None else hook(self, kind, fn)

    def _calc_dispatcher(self, group: str):
        """The callback of an output group (a tick's hot path): generated for this block and group (``_generated``),
        with only the reads it needs and everything it calls looked up once."""
        calc, Y = self._groups[group]
        lines = ["def calc_cb(context, output):"]
        if not self._y_floats:  # an array group's first tick goes through checked views
            lines.append("    if group in first: return checked(context, output, group)")
        lines += self._read_lines(self._calc_u, self._calc_x)
        env = dict(calc=calc, Y=Y, group=group, first=self._first, checked=self._first_calc)
        if self._y_floats:
            Outputs, items, diagnose = self._namespaces[group]
            lines += ["    y = Outputs()",
                      "    calc(context, u, x, y)",
                      "    try:",
                      f"        values = [{items}]",
                      "        if len(values) != size: raise ValueError",
                      "        output.get_mutable_value()[:] = values",
                      "    except (AttributeError, TypeError, ValueError):",
                      "        raise ValueError(diagnose(y)) from None"]
            env.update(Outputs=Outputs, diagnose=diagnose, size=sum(self.output_groups[group].values()))
        else:
            lines.append("    calc(context, u, x, Y((output.get_mutable_value(),)))")
        return self._generated(lines, env)

    def _read_lines(self, read_u: bool, read_x: bool) -> list[str]:
        """The lines of a generated callback that make its input view ``u`` and state view ``x`` (None when it does
        not read them)."""
        if not read_u:
            u = "None"
        elif self._u_floats:
            u = "U(port.Eval(context).tolist())"
        else:
            u = "U((port.Eval(context),))"
        if not read_x:
            x = "None"
        elif self._x_floats:
            x = "X(context.get_discrete_state(index).get_value().tolist())"
        else:
            x = "X((context.get_discrete_state(index).get_value(),))"
        return [f"    u = {u}", f"    x = {x}"]

    def _generated(self, lines: list[str], env: dict):
        """The callback ``lines`` define, its names bound from ``env`` and the block's views, input port and state
        index: one function per block and callback, so Python's specialising interpreter sees one block at each
        site."""
        env = dict(U=self._U, X=self._X, port=self._input_port, index=self._state_index, **env)
        fn = lines[0].split()[1].split("(")[0]
        source = f"def make({', '.join(env)}):\n" + "".join(f"    {line}\n" for line in lines) + f"    return {fn}\n"
        # named by its text (blocks alike share one entry), kept for tracebacks
        filename = f"<{type(self).__name__} {fn} {hashlib.sha1(source.encode()).hexdigest()[:8]}>"
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        scope: dict = {}
        exec(compile(source, filename, "exec"), scope)  # noqa: S102 (our own lines)
        return scope["make"](**env)

    def _abstract_dispatcher(self, name: str):
        calc_abstract = self.calc_abstract

        def abstract_cb(context, value):
            calc_abstract(context, name, value)

        return abstract_cb

    def _first_calc(self, context, output, group: str) -> None:
        """An array group's first calc, through checked views: every signal written, each with its size."""
        calc = self._groups[group][0]
        layout = self.output_layouts[group]
        Y = view_classes(type(self).__name__, group, layout)["array"]
        u = self.input_view(context) if self._calc_u else None
        x = self.state_view(context) if self._calc_x else None
        out = output.get_mutable_value()
        out[:] = math.nan
        calc(context, u, x, Y((out,)))
        unwritten = _unwritten(out.tolist(), layout)
        if unwritten:
            raise ValueError(f"{type(self).__name__}: its calc left the outputs {unwritten} unwritten (or NaN)")
        self._first.discard(group)

    def _update_dispatcher(self):
        """The callback of the state's update (generated, see ``_calc_dispatcher``); its first tick through checked
        views. ``discrete_state`` starts as a copy of the state (Drake's periodic update), the float view's too."""
        lines = ["def update_cb(context, discrete_state):",
                 "    Xn = X",
                 "    if 'update' in first:",
                 "        Xn = X_checked",
                 "        first.discard('update')"]
        u = self._read_lines(self._update_u, False)[0]
        lines.append(u)
        lines.append("    target = discrete_state.get_mutable_value(index)")
        if self._x_floats:
            lines += ["    x = X(context.get_discrete_state(index).get_value().tolist())",
                      "    x_next = Xn(x)",
                      "    update(context, u, x, x_next)",
                      "    target[:] = x_next"]
        else:
            lines += ["    v = context.get_discrete_state(index).get_value()",
                      "    target[:] = v",
                      "    update(context, u, X((v,)), Xn((target,)))"]
        return self._generated(lines, dict(update=self.update, X_checked=self._X_checked, first=self._first))

    @staticmethod
    def _slice_calc(port, sl: slice):
        def calc(context, output):
            output.get_mutable_value()[:] = port.Eval(context)[sl]

        return calc


# ---------------------------------------------------------------------------------------------------- faces
def multiplexed_inputs(system) -> dict[str, slice]:
    """The signals a system's multiplexed ``inputs`` port carries ({} when it has none)."""
    sizes = getattr(system, "input_sizes", {})
    return getattr(system, "input_layout", {}) if len(sizes) > 1 else {}


def bundled_outputs(system) -> dict[str, dict[str, slice]]:
    """{bundle port: the signals it carries} of a system's output groups of several signals ({} when none)."""
    return {group: layout for group, layout in getattr(system, "output_layouts", {}).items() if len(layout) > 1}


def as_block(name: str, system):
    """``system`` as one named block of a diagram, its face: itself (named ``name``) when it has no multiplexed
    inputs and no output bundle, otherwise a Diagram named ``name`` holding it, a ``Multiplexer`` in front of its
    ``inputs`` and a ``Demultiplexer`` behind each output bundle, exporting every signal under its name (multiplexed
    inputs to the multiplexer, other inputs to the system; bundled outputs from the demultiplexers, other outputs
    from the system). A parent diagram's picture then shows named wires, and a tick still pays one input evaluation
    and one Python callback per block (per output group)."""
    inputs, bundles = multiplexed_inputs(system), bundled_outputs(system)
    if not inputs and not bundles:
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
    bundled = set(bundles)
    for group, layout in bundles.items():
        demux = b.AddNamedSystem(f"{group}_slices", Demultiplexer([sl.stop - sl.start for sl in layout.values()]))
        b.Connect(system.GetOutputPort(group), demux.get_input_port())
        for j, signal in enumerate(layout):
            b.ExportOutput(demux.get_output_port(j), signal)
        bundled |= set(layout)
    for i in range(system.num_output_ports()):
        port = system.get_output_port(i)
        if port.get_name() not in bundled:
            b.ExportOutput(port, port.get_name())
    diagram = b.Build()
    diagram.set_name(name)
    return diagram
