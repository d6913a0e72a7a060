"""TouchdownDetector: the contact phase the stabilizer acts on.

The plan says when each foot is in contact; a swing foot may touch the ground a little before its planned touchdown
(tracking errors of millimetres at the end of a slow descent). As BaselineWalkingController does, a swinging foot
whose planned touchdown is at most ``window`` seconds away and whose sole measures more than ``min_force`` newtons is
taken as landed: from then on the wrench QP gives it load and foot damping acts on it, instead of the plan pressing an
"airborne" foot into the floor. Lift-off follows the plan.

Inputs: ``contact_phase`` 2 and ``swing_remaining`` 2 (ReferenceGenerator), ``foot_forces`` 2 (estimator, N).
Output: ``contact_phase`` 2 (1.0 in contact).
"""

from __future__ import annotations

from lomanip.config.sim import SimConfig
from lomanip.systems.block import Block


class TouchdownDetector(Block):
    """Defaults: the scenario defaults ``sim.touchdown_window`` and ``sim.touchdown_force`` (lomanip.config.SimConfig)."""

    def __init__(self, window: float = SimConfig.touchdown_window, min_force: float = SimConfig.touchdown_force):
        super().__init__()
        if window < 0.0 or min_force < 0.0:
            raise ValueError(f"TouchdownDetector: window and min_force must be >= 0, got {window}, {min_force}")
        self._window, self._min_force = window, min_force
        self.declare(inputs={"contact_phase": 2, "swing_remaining": 2, "foot_forces": 2},
                     outputs={"contact_phase": 2}, depends=("inputs",))

    def calc(self, context, u, x, y):
        planned, remaining, forces = u.contact_phase, u.swing_remaining, u.foot_forces
        y.contact_phase = [1.0 if planned[i] > 0.5 or (remaining[i] <= self._window and forces[i] > self._min_force)
                           else 0.0 for i in range(2)]
