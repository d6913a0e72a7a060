"""Per-block timing of a closed loop: exclusive wall time of each block's Python callbacks, per controller tick.

Every Python callback that runs a block is one of ``lomanip.systems.block.Block``'s dispatchers (its outputs, its
state update, an abstract output), so these tools need no list of blocks: they wrap the dispatchers while active,
which must be while the blocks are made (a block binds its dispatchers then: build the diagram inside the ``with``),
and name each call by its system's path in the diagram, as ``lomanip.diagram`` names the blocks: ``ik``,
``st.force_error``, a user's block by its name.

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


def block_name(system) -> str:
    """A system's block name from its path in the diagram: the names below the root, a block's face (the Diagram
    ``as_block`` wraps it in, named alike) counted once, joined by '.'."""
    parts = [p for p in system.GetSystemPathname().split("::") if p][1:]
    names = [p for i, p in enumerate(parts) if i == 0 or p != parts[i - 1]]
    return ".".join(names) or system.get_name()


class _Patched:
    """While active, every block made has its dispatchers wrapped by ``self._wrap(block, kind, fn)``
    (``Block.wrap_dispatcher``)."""

    def __init__(self):
        self._saved = None

    def __enter__(self):
        self._saved = Block.wrap_dispatcher
        Block.wrap_dispatcher = self._wrap
        return self

    def __exit__(self, *exc):
        Block.wrap_dispatcher = self._saved


class ReplayCallbacks(_Patched):
    """Each block callback computes once, then replays that result (an update keeps the state as it is)."""

    def _wrap(self, block, kind: str, fn):
        done = []

        def replay(context, out):
            if kind == "update":  # an update event: the state keeps its value
                if not done:
                    done.append(fn(context, out))
                return None
            if not done:
                fn(context, out)
                value = out.get_value()
                done.append(value.copy() if hasattr(value, "copy") else value)
            elif kind.startswith("abstract"):
                out.set_value(done[0])
            else:
                out.get_mutable_value()[:] = done[0]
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

    def _wrap(self, block, kind: str, fn):
        timer, key = self, id(block)
        self._systems[key] = block

        def wrapped(context, out):
            timer._stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return fn(context, out)
            finally:
                elapsed = time.perf_counter() - t0
                child = timer._stack.pop()
                if timer._stack:
                    timer._stack[-1] += elapsed
                tick = int(context.get_time() / timer.dt + 1e-6)
                timer.samples[key][tick] += elapsed - child
                timer.calls[key] += 1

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
