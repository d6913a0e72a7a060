"""ObjectObserver: a free body's pose and velocity from its model instance's state (for logging and metrics).

Input ``state`` 13 (quaternion w x y z, position, angular velocity, translational velocity, all in world).
Outputs ``pose`` 6 (x, y, z, roll, pitch, yaw) and ``velocity`` 6 (vx, vy, vz, wx, wy, wz).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RollPitchYaw
from pydrake.systems.framework import LeafSystem


class ObjectObserver(LeafSystem):
    def __init__(self):
        super().__init__()
        self._state = self.DeclareVectorInputPort("state", 13)
        self.DeclareVectorOutputPort("pose", 6, self._calc_pose, prerequisites_of_calc={self._state.ticket()})
        self.DeclareVectorOutputPort("velocity", 6, self._calc_vel, prerequisites_of_calc={self._state.ticket()})

    def _calc_pose(self, context, output):
        x = self._state.Eval(context)
        v = output.get_mutable_value()
        v[:3] = x[4:7]
        v[3:] = RollPitchYaw(Quaternion(x[:4] / np.linalg.norm(x[:4]))).vector()

    def _calc_vel(self, context, output):
        x = self._state.Eval(context)
        v = output.get_mutable_value()
        v[:3] = x[10:13]
        v[3:] = x[7:10]
