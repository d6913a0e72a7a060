"""DiscreteLowPass: mc_rtc's first-order low-pass y += (dt / T)(x - y) as a discrete Drake system.

The output is the *updated* value y[k] = y[k-1] + (dt / T)(x[k] - y[k-1]), computed on demand from the current input
(direct feedthrough), and the state stores it at the periodic event: filtering adds no tick of delay. T <= dt passes
the input through.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lomanip.dcm_control import low_pass_step


class DiscreteLowPass(LeafSystem):
    def __init__(self, size: int, dt: float, period: float, initial=None, name_in: str = "u", name_out: str = "y"):
        super().__init__()
        if dt <= 0.0:
            raise ValueError(f"DiscreteLowPass: dt must be > 0, got {dt}")
        if period < 0.0:
            raise ValueError(f"DiscreteLowPass: period must be >= 0 s, got {period}")
        self._dt, self._period = dt, period
        self._u = self.DeclareVectorInputPort(name_in, size)
        y0 = np.zeros(size) if initial is None else np.asarray(initial, dtype=float)
        self._y = self.DeclareDiscreteState(BasicVector(y0))
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self.DeclareVectorOutputPort(
            name_out,
            size,
            self._calc,
            prerequisites_of_calc={self.discrete_state_ticket(self._y), self.input_port_ticket(self._u.get_index())},
        )

    def _filtered(self, context) -> np.ndarray:
        y = context.get_discrete_state(self._y).get_value()
        return low_pass_step(y, self._u.Eval(context), self._dt, self._period)

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._y).get_mutable_value()[:] = self._filtered(context)

    def _calc(self, context, output):
        output.get_mutable_value()[:] = self._filtered(context)
