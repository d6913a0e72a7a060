"""TickLogger: records named vector signals at the controller's periodic update.

Drake's LogVectorOutput samples at *publish* events, which at a tick do not see the plant state the controllers'
discrete updates of that tick saw (the plant's own update runs at the same tick), so every signal a logger pulls
would be computed twice per tick. This logger samples inside a periodic discrete-update event
instead: it sees exactly what the controllers see, and every value it reads is already cached.

The signals arrive concatenated on one input port ``signals`` (the builder puts a C++ ``Multiplexer`` in front), so a
tick costs one input evaluation and one row copy; ``data()`` splits the rows into the named channels.

The row index is the context's tick counter (discrete state), so a simulation from a fresh context (a new
``Simulator`` on the same diagram) starts a new log instead of appending to the previous run's rows; ``data()``
returns the rows of the most recent simulation.
"""

from __future__ import annotations

import numpy as np

from lomanip.systems.block import Block, layout_of


class TickLogger(Block):
    def __init__(self, sizes: dict[str, int], period: float, capacity: int = 1024):
        super().__init__()
        self._slices = layout_of(sizes)
        width = sum(sizes.values())
        self.declare(inputs={"signals": width}, state={"tick": 1}, period=period, views={"inputs": "array"})
        self._rows = np.empty((capacity, width))
        self._time = np.empty(capacity)
        self._count = 0

    def update(self, context, u, x, x_next):
        k = int(x.tick)
        if k == self._time.size:
            self._time = np.resize(self._time, 2 * k)
            grown = np.empty((2 * k, self._rows.shape[1]))
            grown[:k] = self._rows
            self._rows = grown
        self._time[k] = context.get_time()
        self._rows[k] = u.signals
        self._count = k + 1
        x_next.tick = k + 1

    def data(self, context=None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(times, channels) recorded so far (copies): by the simulation of ``context`` (this system's context),
        or by the most recent one."""
        n = self._count if context is None else int(self.state_view(context).tick)
        return self._time[:n].copy(), {name: self._rows[:n, sl].copy() for name, sl in self._slices.items()}
