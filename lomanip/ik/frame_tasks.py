"""Task kinds shipped for ``ik.tasks``: a robot frame's origin held at a height, or at a point of the walking frame.

``frame_height`` (1 row): the world height of ``frame``'s origin held at ``params.height`` [m] (absent: its height
in the nominal posture, the solver's ``q_nominal`` when the IK is built). Row: the z row of the origin's translational
Jacobian; desired velocity k (height - z), capped at ``ik.max_feedback_speed``. E.g. the torso kept at 0.9 m (the
frames ``base``, ``torso``, ``left_sole``, ... are the robot model's, whatever its links are called)::

    ik:
      tasks:
        - {kind: frame_height, frame: torso, weight: 100.0, gain: 20.0, params: {height: 0.9}}

``frame_position`` (3 rows): ``frame``'s origin held at the point ``params.x, y, z`` [m] of the walking frame (each
absent: the frame's coordinate in the nominal posture). The walking frame has its origin at the mean of the two sole
targets and its x axis along the target yaw (the base's and torso's, the soles' mean yaw); its motion is not fed
forward (feedback only). Rows: the origin's translational Jacobian; desired velocity k (target - position), capped
at ``ik.max_feedback_speed``. E.g. the elbows kept out from the body, lightly (``frame``: the elbow links' names in
the robot's URDF)::

    ik:
      tasks:
        - {kind: frame_position, name: left_elbow, frame: <left elbow link>, weight: 10.0, gain: 10.0, params: {y: 0.3}}
        - {kind: frame_position, name: right_elbow, frame: <right elbow link>, weight: 10.0, gain: 10.0,
           params: {y: -0.3}}

Both report the norm of their last position error as ``task.error`` (``WholeBodyIK.task(name).error``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Optional

import numpy as np

from lomanip.config.schema import Section, num
from lomanip.ik.registry import register_task
from lomanip.ik.tasks import KV, ZERO3, IkTask, feedback
from lomanip.layouts import FEET

X_MAX = 10.0  # m: how far from the world origin (frame_height) or the feet (frame_position) a target may lie


@dataclass
class FrameHeightParams(Section):
    """``frame_height``'s params: the target height of the frame's origin in world (absent: the nominal posture's)."""

    height: Optional[float] = num(None, -X_MAX, X_MAX, "m", optional=True)


@dataclass
class FramePositionParams(Section):
    """``frame_position``'s params: the target point of the frame's origin in the walking frame (each coordinate
    absent: the nominal posture's)."""

    x: Optional[float] = num(None, -X_MAX, X_MAX, "m", optional=True)
    y: Optional[float] = num(None, -X_MAX, X_MAX, "m", optional=True)
    z: Optional[float] = num(None, -X_MAX, X_MAX, "m", optional=True)


class _FramePointTask(IkTask):
    """A task on the translational velocity of ``frame``'s origin in world (its rows ``axes`` of x, y, z)."""

    needs_frame = True
    axes: ClassVar[slice] = slice(0, 3)

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        plant = ik.plant
        self._ctx = ik.ctx
        self._jac = plant.CalcJacobianTranslationalVelocity
        self._W = plant.world_frame()
        self._origin = np.zeros(3)
        self._vmax = ik.cfg.max_feedback_speed

    def origin_rows(self) -> list:
        """The frame origin's translational velocity Jacobian (rows ``axes``) written into J; its position in world."""
        frame, ctx, W = self.frame, self._ctx, self._W
        self.J[:] = self._jac(ctx, KV, frame, self._origin, W, W)[self.axes]
        return frame.CalcPoseInWorld(ctx).translation().tolist()

    def nominal(self, ik) -> tuple[list, list, float]:
        """The frame's origin, the mean of the soles and their mean yaw in the nominal posture ``ik.q_nominal`` (the
        solver's context is left at the configuration it had)."""
        plant, ctx = ik.plant, ik.ctx
        q = plant.GetPositions(ctx)
        plant.SetPositions(ctx, ik.q_nominal)
        p = self.frame.CalcPoseInWorld(ctx).translation().tolist()
        soles = [ik.frame_pose(f"{s}_sole") for s in FEET]
        plant.SetPositions(ctx, q)
        mid = (0.5 * (soles[0][0] + soles[1][0])).tolist()
        yaw = math.atan2(sum(R[1, 0] for _, R in soles), sum(R[0, 0] for _, R in soles))
        return p, mid, yaw


@register_task
class FrameHeightTask(_FramePointTask):
    """``frame_height``: the world height of ``frame``'s origin (see the module docstring)."""

    kind = "frame_height"
    params_schema = FrameHeightParams
    size = 1
    axes = slice(2, 3)

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        height = self.params.height
        self.height = self.nominal(ik)[0][2] if height is None else float(height)

    def update(self, q, t):
        e = self.height - self.origin_rows()[2]
        self.error = abs(e)
        vmax, v = self._vmax, self.k * e
        return (vmax if v > vmax else -vmax if v < -vmax else v,)


@register_task
class FramePositionTask(_FramePointTask):
    """``frame_position``: ``frame``'s origin at a point of the walking frame (see the module docstring)."""

    kind = "frame_position"
    params_schema = FramePositionParams
    size = 3

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        p, mid, yaw = self.nominal(ik)
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = p[0] - mid[0], p[1] - mid[1]
        nominal = (c * dx + s * dy, -s * dx + c * dy, p[2] - mid[2])  # in the nominal walking frame
        given = (self.params.x, self.params.y, self.params.z)
        self.point = tuple(n if g is None else float(g) for n, g in zip(nominal, given))

    def target(self, t) -> tuple:
        """The target point in world: ``point`` in the walking frame of the tick's sole targets and yaw."""
        f0, f1 = t.foot
        c, s = math.cos(t.yaw), math.sin(t.yaw)
        x, y, z = self.point
        return (0.5 * (f0[0] + f1[0]) + c * x - s * y, 0.5 * (f0[1] + f1[1]) + s * x + c * y,
                0.5 * (f0[2] + f1[2]) + z)

    def update(self, q, t):
        px, py, pz = self.origin_rows()
        tx, ty, tz = self.target(t)
        e = (tx - px, ty - py, tz - pz)
        self.error = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        return feedback(ZERO3, e, self.k, self._vmax)
