"""TickLogger: records named vector signals at the controller's periodic update.

Drake's LogVectorOutput samples at *publish* events, which at a tick come before the discrete updates; the plant's
own update runs first at a tick, so the controllers see a different plant state than a publish does and every signal
a logger pulls would be computed twice per tick. This logger samples inside a periodic discrete-update event
instead: it sees exactly what the controllers see, and every value it reads is already cached.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem


class TickLogger(LeafSystem):
    def __init__(self, sizes: dict[str, int], period: float, capacity: int = 1024):
        super().__init__()
        self._ports = {name: self.DeclareVectorInputPort(name, n) for name, n in sizes.items()}
        self._buffers = {name: np.empty((capacity, n)) for name, n in sizes.items()}
        self._time = np.empty(capacity)
        self._count = 0
        self._tick = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._record)

    def _record(self, context, discrete_state):
        k = self._count
        if k == self._time.size:
            self._time = np.resize(self._time, 2 * k)
            for name, buf in self._buffers.items():
                grown = np.empty((2 * k, buf.shape[1]))
                grown[:k] = buf
                self._buffers[name] = grown
        self._time[k] = context.get_time()
        for name, port in self._ports.items():
            self._buffers[name][k] = port.Eval(context)
        self._count = k + 1
        discrete_state.get_mutable_vector(self._tick).get_mutable_value()[0] = k + 1

    def reset(self) -> None:
        self._count = 0

    def data(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(times, channels) recorded so far (copies)."""
        n = self._count
        return self._time[:n].copy(), {name: buf[:n].copy() for name, buf in self._buffers.items()}
