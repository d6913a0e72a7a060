"""ObjectObserver: the manipulated object's pose and velocity from its model instance's state (for logging and
metrics).

Input ``state`` (nq + nv): the instance's positions then velocities, its floating body first (quaternion w x y z,
position; angular velocity, translational velocity, all in world), then any joints of its own (e.g. a wheel's
axle). Outputs ``pose`` 6 (x, y, z, roll, pitch, yaw), ``velocity`` 6 (vx, vy, vz, wx, wy, wz) and, when the object
has joints, ``joint_positions`` and ``joint_velocities``.
"""

from __future__ import annotations

from lomanip.spatial import rpy_from_quaternion
from lomanip.systems.block import Block


class ObjectObserver(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("pose", "velocity")
    LOGGED_FULL = ()

    def __init__(self, num_positions: int = 7, num_velocities: int = 6):
        super().__init__()
        self._nq, self._nv = num_positions, num_velocities
        outputs = {"pose": 6, "velocity": 6}
        joints = num_positions - 7
        if joints > 0:
            outputs |= {"joint_positions": joints, "joint_velocities": num_velocities - 6}
            self.LOGGED = self.LOGGED + ("joint_positions", "joint_velocities")
        self.declare(inputs={"state": num_positions + num_velocities}, outputs=outputs, depends=("inputs",),
                     views={"inputs": "array", "outputs": "array"})

    def calc(self, context, u, x, y):
        s, nq = u.state, self._nq  # the floating body's quaternion, position; angular, linear velocity; the joints
        y.pose = (*s[4:7], *rpy_from_quaternion(s[:4]))
        y.velocity = (*s[nq + 3 : nq + 6], *s[nq : nq + 3])
        if nq > 7:
            y.joint_positions = s[7:nq]
            y.joint_velocities = s[nq + 6 :]
