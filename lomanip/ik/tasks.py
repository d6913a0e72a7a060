"""The tasks of the whole-body IK: each gives its rows of the stacked Jacobian, their weights and desired velocities.

A task (``IkTask``) has a ``name``, ``size`` rows, a ``weight`` and a ``gain`` K [1/s], applied as the per-second
rate ``k = rate_gain(K, dt)`` that makes an error decay by exp(-K dt) per tick. The solver (``WholeBodyIK``) gives
each task, once, views of its rows of the stacked Jacobian J (``size`` x nv) and of the row weights w (``bind``);
each tick every task with rows writes its Jacobian rows in place and returns its desired row velocities
(feed-forward + k * error, the feedback capped by ``feedback``) from the configuration and the tick's targets
(``TickTargets``), in the solver's order; the solver assembles H = J^T (w J) and g = (w J)^T rows, then each task
with terms of its own (the posture) adds them to H and g (``add_to_qp``).

The built-in tasks, in the order of the rows (``builtin_tasks``):

- ``com`` (3): the CoM velocity, J from the mass matrix's floating-base translation rows / M;
- ``left_sole``, ``right_sole`` (6 each): the sole frame's spatial velocity in world, orientation rows then position;
- ``left_gripper``, ``right_gripper`` (6 each): likewise, while the hand is active (in contact); its rows and weights
  are zeroed once when the hand leaves contact;
- ``base`` (3): the floating base's angular velocity, upright and facing the target yaw (constant rows: it is v[0:3]);
- ``torso`` (3): the torso frame's angular velocity, upright and facing the target yaw;
- ``posture`` (no rows): w_post |v_joints - k_post (q_nominal - q)|^2 + eps |v|^2, straight into H's diagonal and g.

Their weights and gains are ``IkConfig``'s ``weight_*`` / ``gain_*``; position feedback is capped at
``max_feedback_speed``, orientation feedback at ``max_feedback_rate``. Tasks added from config (``ik.tasks``) follow
them, each a kind registered with ``lomanip.ik.register_task`` (lomanip/ik/registry.py). Each tick's arithmetic on
3-vectors is Python float arithmetic (numpy's per-call cost exceeds the work on such vectors).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from lomanip.config.controller import IkConfig
from lomanip.dcm_control import rate_gain
from lomanip.layouts import FEET, HANDS
from lomanip.spatial import orientation_error_floats, quaternion_rows

ZERO3 = (0.0, 0.0, 0.0)
_ZERO6 = (0.0,) * 6
KV = JacobianWrtVariable.kV


def feedback(feedforward, error, gain: float, limit: float) -> tuple:
    """feedforward + gain * error (3 floats each), the feedback term scaled down to norm ``limit`` if longer (float
    arithmetic: no numpy call per task)."""
    ex, ey, ez = error
    n = gain * math.sqrt(ex * ex + ey * ey + ez * ez)
    k = gain * (limit / n) if n > limit else gain
    fx, fy, fz = feedforward
    return fx + k * ex, fy + k * ey, fz + k * ez


class TickTargets:
    """One tick's targets as ``WholeBodyIK.solve_floats`` got them (Python floats, world frame): ``com``, ``com_vel``
    (3 each); ``foot``, ``foot_vel`` (per sole: pose x y z roll pitch yaw; velocity vx vy vz wx wy wz); ``hand`` (per
    gripper: pose); ``active`` (per hand: in contact); ``yaw`` (the base's and torso's). The solver refills one
    object every tick."""

    __slots__ = ("com", "com_vel", "foot", "foot_vel", "hand", "active", "yaw")

    def __init__(self):
        self.com = self.com_vel = ZERO3
        self.foot = self.foot_vel = self.hand = ((0.0,) * 6, (0.0,) * 6)
        self.active = (False, False)
        self.yaw = 0.0


class IkTask:
    """A task of the whole-body IK (see the module docstring). Subclasses set ``size`` (rows; 0 for a task that only
    adds terms to H and g) and implement ``update`` (rows) and/or ``add_to_qp`` (terms of their own); a kind added
    from config also sets ``kind`` (its name in ``ik.tasks[i].kind``), ``params_schema`` (a ``Section`` dataclass of
    numbers for ``ik.tasks[i].params``, or None) and ``needs_frame`` (it acts on ``ik.tasks[i].frame``), and is
    registered with ``lomanip.ik.register_task``.

    ``frame`` (the robot's Drake frame, for kinds that need one) and ``params`` (the validated params section) are
    what the config gave. ``error``: the norm of the task's last error, where it has one (nan otherwise)."""

    kind: ClassVar[str] = ""
    params_schema: ClassVar[type | None] = None
    needs_frame: ClassVar[bool] = False
    size: int = 0

    error: float = math.nan

    def __init__(self, name: str, weight: float, gain: float, *, frame=None, params=None):
        self.name, self.weight, self.gain = name, float(weight), float(gain)
        self.frame, self.params = frame, params
        self.J = self.w = None
        self.k = 0.0

    def bind(self, ik, J: np.ndarray, w: np.ndarray) -> None:
        """Called once by the solver ``ik`` (a ``WholeBodyIK``): ``J`` (size x nv) and ``w`` (size) are the task's
        views of the stacked Jacobian and the row weights. Sets every row's weight to ``weight`` and ``k`` to the
        gain exact over one tick; subclasses extend it to cache what their ``update`` reads (the plant, its context,
        the feedback caps ``ik.cfg.max_feedback_speed`` / ``max_feedback_rate``)."""
        self.J, self.w = J, w
        w[:] = self.weight
        self.k = rate_gain(self.gain, ik.dt)

    def update(self, q: np.ndarray, t: TickTargets):
        """This tick's Jacobian rows written into ``self.J`` (the configuration ``q`` is already set in the solver's
        context) and the desired row velocities returned as ``size`` floats."""
        raise NotImplementedError

    def add_to_qp(self, H: np.ndarray, g: np.ndarray, q: np.ndarray) -> None:
        """Terms of the task's own added to the cost 1/2 v^T H v - g^T v (after the rows' H = J^T W J, g = W J^T
        rows)."""


class _ReportedTask(IkTask):
    """A built-in task whose error norm the solver reports: it writes it into ``ik.last_errors[slot]``."""

    slot: int = 0

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        self._errors = ik.last_errors

    @property
    def error(self) -> float:
        return float(self._errors[self.slot])


class CoMTask(_ReportedTask):
    """The CoM velocity: J_com = the mass matrix's rows of the floating base's translational velocity (v[3:6], in
    world) / M, which are the total linear momentum's (exact, and the composite-body mass matrix is cheaper than
    Drake's body-by-body CoM Jacobian); rows = dc^d + k (c^d - c). Reports its error in ``last_errors[0]``."""

    size = 3

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        self._plant, self._ctx = ik.plant, ik.ctx
        self._inv_mass = 1.0 / ik.plant.CalcTotalMass(ik.ctx)
        self._vmax = ik.cfg.max_feedback_speed

    def jacobian(self) -> np.ndarray:
        """3 x nv Jacobian of the CoM velocity in world at the context's configuration."""
        return self._plant.CalcMassMatrix(self._ctx)[3:6] * self._inv_mass

    def update(self, q, t):
        plant, ctx, J = self._plant, self._ctx, self.J
        J[:] = plant.CalcMassMatrix(ctx)[3:6]
        J *= self._inv_mass
        cx, cy, cz = plant.CalcCenterOfMassPositionInWorld(ctx).tolist()
        tx, ty, tz = t.com
        e = (tx - cx, ty - cy, tz - cz)
        self._errors[0] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        return feedback(t.com_vel, e, self.k, self._vmax)


class _FrameTask(IkTask):
    """A task on a frame's spatial velocity in world (Drake's Jacobian: angular rows, then linear)."""

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        self._ctx = ik.ctx
        self._jac = ik.plant.CalcJacobianSpatialVelocity
        self._W = ik.plant.world_frame()
        self._origin = np.zeros(3)
        self._vmax, self._wmax = ik.cfg.max_feedback_speed, ik.cfg.max_feedback_rate

    def spatial_rows(self) -> list:
        """The frame's spatial velocity Jacobian (6 rows) written into J; the rows of its pose in world (4 x 4)."""
        frame, ctx, W = self.frame, self._ctx, self._W
        self.J[:] = self._jac(ctx, KV, frame, self._origin, W, W)
        return frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist()


class _LimbTask(_FrameTask, _ReportedTask):
    """Limb ``index``'s frame (of ``limbs``, named ``<limb>_<part>``): 6 rows, its position error reported in
    ``last_errors[first_slot + index]``."""

    size = 6
    limbs: ClassVar[tuple[str, ...]] = FEET
    part: ClassVar[str] = ""
    first_slot: ClassVar[int] = 0

    def __init__(self, index: int, frame, weight: float, gain: float):
        super().__init__(f"{self.limbs[index]}_{self.part}", weight, gain, frame=frame)
        self.index, self.slot = index, self.first_slot + index


class SoleTask(_LimbTask):
    """Sole ``index`` (of ``FEET``): its frame's angular and linear velocity in world (6 rows), rows = the foot
    velocity command + k (orientation error; position error). Reports the position error in ``last_errors[1 +
    index]`` and its position in ``ik.sole_positions[index]``."""

    limbs, part, first_slot = FEET, "sole", 1

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        self._positions = ik.sole_positions

    def update(self, q, t):
        i, m = self.index, self.spatial_rows()
        p = (m[0][3], m[1][3], m[2][3])
        self._positions[i] = p
        tp, tv = t.foot[i], t.foot_vel[i]
        e = (tp[0] - p[0], tp[1] - p[1], tp[2] - p[2])
        self._errors[self.slot] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        k = self.k
        return feedback(tv[3:], orientation_error_floats(tp[3:], m), k, self._wmax) + feedback(tv[:3], e, k,
                                                                                              self._vmax)


class GripperTask(_LimbTask):
    """Gripper ``index`` (of ``HANDS``), while its hand is active: its frame's angular and linear velocity in world (6
    rows), rows = k (orientation error; position error) toward the hand target, weight ``weight``. An inactive hand's
    rows and weights are zero (set once, when it leaves contact). Reports the position error in ``last_errors[3 +
    index]`` (kept from the last active tick)."""

    limbs, part, first_slot = HANDS, "gripper", 3

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        w[:] = 0.0  # set while the hand is active
        self._live = True  # whether the rows of J and w may be non-zero

    def update(self, q, t):
        i = self.index
        if not t.active[i]:
            if self._live:  # zero the rows once, when the hand leaves contact
                self.w[:] = 0.0
                self.J[:] = 0.0
                self._live = False
            return _ZERO6
        m = self.spatial_rows()
        tp = t.hand[i]
        e = (tp[0] - m[0][3], tp[1] - m[1][3], tp[2] - m[2][3])
        self._errors[self.slot] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        k = self.k
        rows = feedback(ZERO3, orientation_error_floats(tp[3:], m), k, self._wmax) + feedback(ZERO3, e, k, self._vmax)
        self.w[:] = self.weight
        self._live = True
        return rows


class BaseOrientationTask(IkTask):
    """The floating base upright, facing the target yaw: its angular velocity in world is v[0:3], so its 3 rows of J
    are the constant [I 0] (set once); rows = k * orientation error, its rotation read from the quaternion q[0:4]."""

    size = 3

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        J[:, 0:3] = np.eye(3)
        self._wmax = ik.cfg.max_feedback_rate

    @staticmethod
    def rotation(q: np.ndarray) -> tuple:
        """Rows of the floating base's rotation matrix from its quaternion q[0:4] (w, x, y, z; unit)."""
        return quaternion_rows(*q[:4].tolist())

    def update(self, q, t):
        return feedback(ZERO3, orientation_error_floats((0.0, 0.0, t.yaw), self.rotation(q)), self.k, self._wmax)


class TorsoOrientationTask(_FrameTask):
    """The torso frame upright, facing the target yaw: the angular rows of its spatial velocity Jacobian (3 rows),
    rows = k * orientation error."""

    size = 3

    def update(self, q, t):
        frame, ctx, W = self.frame, self._ctx, self._W
        self.J[:] = self._jac(ctx, KV, frame, self._origin, W, W)[:3]
        m = frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist()
        return feedback(ZERO3, orientation_error_floats((0.0, 0.0, t.yaw), m), self.k, self._wmax)


class PostureTask(IkTask):
    """The posture, no rows: w_post |v_joints - k_post (q_nominal - q)|^2 on the joints plus ``regularization`` |v|^2
    on every velocity (which keeps H positive definite), added straight to H's diagonal and to g. ``q_nominal`` is the
    solver's (settable)."""

    def __init__(self, weight: float, gain: float, regularization: float):
        super().__init__("posture", weight, gain)
        self.regularization = regularization

    def bind(self, ik, J, w):
        super().bind(ik, J, w)
        self._ik = ik
        nv = ik.nv
        self._diag = np.full(nv, self.regularization)
        self._diag[6:] += self.weight
        self._stride = nv + 1
        self._pull = self.weight * self.k

    def add_to_qp(self, H, g, q):
        H.flat[:: self._stride] += self._diag  # posture weight on the joints, regularisation on all
        g[6:] += self._pull * (self._ik.q_nominal[7:] - q[7:])


def builtin_tasks(cfg: IkConfig, robot) -> list[IkTask]:
    """The built-in tasks of ``cfg`` on the control robot ``robot``, in the order of their rows: CoM, soles, grippers
    (the rows ``static_torques`` reads), base and torso orientation, posture."""
    return [
        CoMTask("com", cfg.weight_com, cfg.gain_com),
        *(SoleTask(i, robot.sole_frames[s], cfg.weight_foot, cfg.gain_foot) for i, s in enumerate(FEET)),
        *(GripperTask(i, robot.gripper_frames[s], cfg.weight_hand, cfg.gain_hand) for i, s in enumerate(HANDS)),
        BaseOrientationTask("base", cfg.weight_base, cfg.gain_orientation),
        TorsoOrientationTask("torso", cfg.weight_torso, cfg.gain_orientation, frame=robot.torso_frame),
        PostureTask(cfg.weight_posture, cfg.gain_posture, cfg.regularization),
    ]
