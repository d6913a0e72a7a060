"""ObjectObserver: the manipulated object's pose and velocity from its model instance's state (for logging and
metrics).

Input ``state`` (nq + nv): the instance's positions then velocities, its floating body first (quaternion w x y z,
position; angular velocity, translational velocity, all in world), then any joints of its own (e.g. a wheel's
axle). Outputs ``pose`` 6 (x, y, z, roll, pitch, yaw), ``velocity`` 6 (vx, vy, vz, wx, wy, wz) and, when the object
has joints, ``joint_positions`` and ``joint_velocities``.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from lomanip.spatial import rpy_from_quaternion
from lomanip.systems.bundle import declare_bundle


class ObjectObserver(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("pose", "velocity")
    LOGGED_FULL = ()

    def __init__(self, num_positions: int = 7, num_velocities: int = 6):
        super().__init__()
        self._nq, self._nv = num_positions, num_velocities
        self._state = self.DeclareVectorInputPort("state", num_positions + num_velocities)
        sizes = {"pose": 6, "velocity": 6}
        joints = num_positions - 7
        if joints > 0:
            sizes |= {"joint_positions": joints, "joint_velocities": num_velocities - 6}
            self.LOGGED = self.LOGGED + ("joint_positions", "joint_velocities")
        declare_bundle(self, sizes, self._calc, {self._state.ticket()})

    def _calc(self, context, output):
        x = self._state.Eval(context)
        nq = self._nq
        v = output.get_mutable_value()
        v[:3] = x[4:7]
        v[3:6] = rpy_from_quaternion(x[:4])
        v[6:9] = x[nq + 3:nq + 6]
        v[9:12] = x[nq:nq + 3]
        if nq > 7:
            v[12:12 + nq - 7] = x[7:nq]
            v[12 + nq - 7:] = x[nq + 6:]
