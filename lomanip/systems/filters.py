"""DiscreteLowPass: the first-order low-pass T dy/dt = x - y as a discrete Drake system, y += a (x - y) with
a = 1 - exp(-dt / T) (exact for an input held over the tick: the same time constant at every controller period).

The output is the *updated* value y[k] = y[k-1] + a (x[k] - y[k-1]), computed on demand from the current input
(direct feedthrough), and the state stores it at the periodic event: filtering adds no tick of delay. T = 0 passes
the input through.

It is Drake's own discrete ``LinearSystem`` (C++, no Python callback per tick) with state s[k] = y[k-1]:
s[k+1] = (1 - a) s[k] + a x[k], y[k] = (1 - a) s[k] + a x[k]. Ports ``u0`` (input) and ``y0``.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.primitives import LinearSystem

from lomanip.dcm_control import low_pass_gain


class DiscreteLowPass(LinearSystem):
    def __init__(self, size: int, dt: float, period: float, initial=None):
        if dt <= 0.0:
            raise ValueError(f"DiscreteLowPass: dt must be > 0, got {dt}")
        if period < 0.0:
            raise ValueError(f"DiscreteLowPass: period must be >= 0 s, got {period}")
        a = low_pass_gain(dt, period)
        eye = np.eye(size)
        super().__init__(A=(1.0 - a) * eye, B=a * eye, C=(1.0 - a) * eye, D=a * eye, time_period=dt)
        if initial is not None:
            self.configure_default_state(np.asarray(initial, dtype=float))
