"""External loads on robot bodies as Drake ``ExternallyAppliedSpatialForce``s.

``WrenchLoads`` applies, to each listed body at a point fixed in it, a world-frame wrench that follows a time profile
(``lomanip.profiles.WrenchProfile``: ramps, holds, sinusoids), sampled once on the plant's time grid so the plant's
per-step evaluation is an index. The HandLoad of the test cases is such a load on the wrist sensor links: its reference
part is what the ReferenceGenerator plans for, its disturbance part is not.

Output port ``spatial_forces``: list of ExternallyAppliedSpatialForce, for the plant's applied spatial force input (or
an ExternallyAppliedSpatialForceMultiplexer).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, ExternallyAppliedSpatialForce_

from lomanip.profiles import WrenchProfile
from lomanip.systems.block import Block


class WrenchLoads(Block):
    def __init__(self, loads: list[tuple], time_step: float, duration: float):
        """``loads``: (Body, p_BoBq_B, profile or list of profiles summed) triples; sampled every ``time_step`` up to
        ``duration``."""
        super().__init__()
        self._dt = time_step
        n = int(math.ceil(duration / time_step)) + 2
        times = np.arange(n) * time_step
        self._samples = []
        self._forces = []
        for body, point, profiles in loads:
            if isinstance(profiles, WrenchProfile):
                profiles = [profiles]
            f, m = np.zeros((n, 3)), np.zeros((n, 3))
            for profile in profiles:
                pf, pm = profile.evaluate(times)
                f += pf
                m += pm
            self._samples.append((f, m))
            force = ExternallyAppliedSpatialForce()
            force.body_index = body.index()
            force.p_BoBq_B = np.asarray(point, float)
            self._forces.append(force)
        self.declare(depends=("time",), abstract_outputs={
            "spatial_forces": lambda: Value[list[ExternallyAppliedSpatialForce_[float]]]()})
        self._n = n

    def wrench_at(self, t: float) -> list[tuple[np.ndarray, np.ndarray]]:
        k = min(int(t / self._dt + 1e-6), self._n - 1)
        return [(f[k], m[k]) for f, m in self._samples]

    def calc_abstract(self, context, name, output):
        out = []
        for force, (f, m) in zip(self._forces, self.wrench_at(context.get_time())):
            force.F_Bq_W = SpatialForce(m, f)
            out.append(force)
        output.set_value(out)

