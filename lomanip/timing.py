"""Per-block timing of a closed loop: exclusive wall time of each block's Python callbacks, per controller tick.

Every Python callback that runs a block is one of ``lomanip.systems.block.Block``'s dispatchers (its outputs, its
state update, an abstract output), looked up at each call, so these tools need no list of blocks: they wrap the
dispatchers while active (around the simulation; blocks made before or after alike) and name each call by its
system's path in the diagram, as ``lomanip.diagram`` names the blocks: ``ik``, ``st.force_error``, a user's block by
its name.

``BlockTimer`` attributes each call's exclusive time (nested evaluations of upstream blocks are subtracted from the
caller) to the tick floor(t / dt) and to its block. ``ReplayCallbacks`` makes each callback compute once and then
replay its first result (an output copies it, an update does nothing): the closed loop's cost with free Python
blocks, i.e. what the diagram, the events, the callbacks' crossings into Python and the plant cost on their own (the
robot then holds its first commands: it stands).
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from lomanip.systems.block import Block

DISPATCHERS = ("_calc_cb", "_update_cb", "_abstract_cb")  # Block's: every Python callback of every block


def block_name(system) -> str:
    """A system's block name from its path in the diagram: the names below the root, a block's face (the Diagram
    ``as_block`` wraps it in, named alike) counted once, joined by '.'."""
    parts = [p for p in system.GetSystemPathname().split("::") if p][1:]
    names = [p for i, p in enumerate(parts) if i == 0 or p != parts[i - 1]]
    return ".".join(names) or system.get_name()


class _Patched:
    """Replaces Block's dispatchers by ``self._wrap(fn)`` while active (before the diagram is built)."""

    def __init__(self):
        self._saved: list[tuple[str, object]] = []

    def __enter__(self):
        for name in DISPATCHERS:
            fn = Block.__dict__[name]
            self._saved.append((name, fn))
            setattr(Block, name, self._wrap(fn))
        return self

    def __exit__(self, *exc):
        for name, fn in reversed(self._saved):
            setattr(Block, name, fn)
        self._saved.clear()


class ReplayCallbacks(_Patched):
    """Each block callback computes once per system and output, then replays that result."""

    def _wrap(self, fn):
        done: dict = {}

        def replay(obj, context, *args):
            if fn.__name__ == "_update_cb":  # an update event: the state keeps its value
                if id(obj) not in done:
                    done[id(obj)] = fn(obj, context, *args)
                return None
            out = args[-1]  # (output) or, for an abstract port, (name, value)
            key = (id(obj), *args[:-1])
            if key not in done:
                fn(obj, context, *args)
                value = out.get_value()
                done[key] = value.copy() if hasattr(value, "copy") else value
            elif fn.__name__ == "_abstract_cb":
                out.set_value(done[key])
            else:
                out.get_mutable_value()[:] = done[key]
            return None

        return replay


class BlockTimer(_Patched):
    def __init__(self, dt: float):
        super().__init__()
        self.dt = dt
        self.samples: dict[int, dict[int, float]] = defaultdict(lambda: defaultdict(float))  # id(system) -> tick
        self.calls: dict[int, int] = defaultdict(int)
        self._systems: dict[int, object] = {}
        self._stack: list[float] = []

    def _wrap(self, fn):
        timer = self

        def wrapped(obj, context, *args, **kwargs):
            timer._stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return fn(obj, context, *args, **kwargs)
            finally:
                elapsed = time.perf_counter() - t0
                child = timer._stack.pop()
                if timer._stack:
                    timer._stack[-1] += elapsed
                tick = int(context.get_time() / timer.dt + 1e-6)
                timer.samples[id(obj)][tick] += elapsed - child
                timer.calls[id(obj)] += 1
                timer._systems.setdefault(id(obj), obj)

        return wrapped

    def medians_us(self, ticks: int) -> dict[str, float]:
        """Median over ``ticks`` controller ticks of each block's exclusive time per tick [us] (0 for idle ticks),
        by block name; a block inside another (the stabilizer's) also adds to its parent's total ("st")."""
        per_block: dict[str, np.ndarray] = {}
        for key, samples in self.samples.items():
            name = block_name(self._systems[key])
            per_tick = per_block.setdefault(name, np.zeros(ticks))
            for k, v in samples.items():
                if 0 <= k < ticks:
                    per_tick[k] += v
        out = {name: float(np.median(t) * 1e6) for name, t in sorted(per_block.items())}
        parents: dict[str, float] = defaultdict(float)
        for name, us in out.items():
            if "." in name:
                parents[name.split(".")[0]] += us
        for parent, us in parents.items():
            out[parent] = out.get(parent, 0.0) + us
        return out

    def calls_by_block(self) -> dict[str, int]:
        """How many times each block's callbacks ran."""
        out: dict[str, int] = defaultdict(int)
        for key, n in self.calls.items():
            out[block_name(self._systems[key])] += n
        return dict(out)
