"""ObjectObserver: a free body's pose and velocity from its model instance's state (for logging and metrics).

Input ``state`` 13 (quaternion w x y z, position, angular velocity, translational velocity, all in world).
Outputs ``pose`` 6 (x, y, z, roll, pitch, yaw) and ``velocity`` 6 (vx, vy, vz, wx, wy, wz).
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from lomanip.spatial import rpy_from_quaternion
from lomanip.systems.bundle import declare_bundle


class ObjectObserver(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("pose", "velocity")
    LOGGED_FULL = ()

    def __init__(self):
        super().__init__()
        self._state = self.DeclareVectorInputPort("state", 13)
        declare_bundle(self, {"pose": 6, "velocity": 6}, self._calc, {self._state.ticket()})

    def _calc(self, context, output):
        x = self._state.Eval(context)
        v = output.get_mutable_value()
        v[:3] = x[4:7]
        v[3:6] = rpy_from_quaternion(x[:4])
        v[6:9] = x[10:13]
        v[9:12] = x[7:10]
