"""The whole-body differential IK on the "control robot": a multi-task weighted QP on joint velocities.

``WholeBodyIK`` holds its own plant context (kinematics only, no SceneGraph) and solves, each tick,

    min_v  sum_i w_i |J_i v - v_i*|^2 + w_post |v_joints - K_post (q_nom - q)|^2 + eps |v|^2
    s.t.   joint position limits over the tick (q + v dt within limits) and joint velocity limits,

with v the generalized velocities including the floating base. The tasks (lomanip.ik.tasks: v_i* = feed-forward +
K (target - current)) are the built-in ones, CoM (3), both soles 6-D, both grippers 6-D (when the hand is in
contact), base and torso orientation, posture, then those the config adds (``IkConfig.tasks``, kinds registered with
``lomanip.ik.register_task``); each writes its rows of the stacked Jacobian, preallocated once, and the solver
assembles H = J^T (w J), g = (w J)^T rows, then the posture's terms. The equality-free optimum is computed by
Cholesky; when it violates a bound, OSQP (set up once, updated, warm-started) solves the bounded QP. The control
robot is integrated with the floating base's quaternion advanced by the exact exponential map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp
from scipy.linalg.lapack import dposv

from lomanip.config.controller import IkConfig
from lomanip.ik.registry import build_tasks, named_frames
from lomanip.ik.tasks import CoMTask, GripperTask, IkTask, SoleTask, TickTargets
from lomanip.qp import INF, CscPattern
from lomanip.robot.plant import Robot
from lomanip.spatial import clamp


def integrate_configuration(q: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
    """q (quaternion w x y z, position, joints) advanced by v (angular velocity in world, linear velocity in world,
    joint rates) over dt: the base rotation by the exact exponential map (R_new = exp(w dt) R, a world-frame angular
    velocity), then re-normalised."""
    out = q + dt * np.concatenate((v[:1], v))  # joints and base position; the quaternion's entries are replaced
    wx, wy, wz = (v[:3] * dt).tolist()
    angle = math.sqrt(wx * wx + wy * wy + wz * wz)
    a0, a1, a2, a3 = q[:4].tolist()
    if angle > 1e-12:
        s = math.sin(0.5 * angle) / angle
        c, x, y, z = math.cos(0.5 * angle), wx * s, wy * s, wz * s
        a0, a1, a2, a3 = (c * a0 - x * a1 - y * a2 - z * a3, c * a1 + x * a0 + y * a3 - z * a2,
                          c * a2 - x * a3 + y * a0 + z * a1, c * a3 + x * a2 - y * a1 + z * a0)
    n = 1.0 / math.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    out[:4] = (a0 * n, a1 * n, a2 * n, a3 * n)
    return out


@dataclass
class IkTargets:
    """Targets of one tick (world frame). Poses are xyz + rpy; velocities (v, omega) for soles, (omega, v) nowhere:
    all 6-vectors of velocity are (vx, vy, vz, wx, wy, wz)."""

    com: np.ndarray
    com_vel: np.ndarray
    foot_pose: np.ndarray  # (2, 6)
    foot_vel: np.ndarray  # (2, 6)
    hand_pose: np.ndarray  # (2, 6)
    hand_active: np.ndarray  # (2,) bool
    base_yaw: float


class WholeBodyIK:
    """The IK of the control robot ``robot``: ``cfg``'s tasks (built-in, then ``cfg.tasks``), controller period
    ``dt``, the posture task's ``q_nominal`` (settable); ``always_osqp``: the bounded QP every tick (tests).
    ``tasks``: the task objects in the order of their rows (``task(name)`` finds one); ``last_errors``: the CoM's,
    soles' and grippers' position error norms of the last solve (6 floats, the last unused)."""

    def __init__(self, robot: Robot, cfg: IkConfig, dt: float, q_nominal: np.ndarray, always_osqp: bool = False):
        self.robot, self.cfg, self.dt = robot, cfg, dt
        self.always_osqp = always_osqp
        plant = robot.plant
        self.plant = plant
        self.ctx = plant.CreateDefaultContext()
        self.nv = plant.num_velocities()
        self.nq = plant.num_positions()
        self.q_nominal = np.asarray(q_nominal, float).copy()
        bases = [plant.get_body(i) for i in plant.GetFloatingBaseBodies()]
        if len(bases) != 1 or bases[0].floating_velocities_start_in_v() != 0:
            raise ValueError("WholeBodyIK: the control plant must hold one free body, the robot's floating base, with "
                             "its velocities first (the CoM Jacobian reads the mass matrix's base rows)")
        self._weight = plant.CalcTotalMass(self.ctx) * plant.gravity_field().gravity_vector()  # M g, world
        lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        margin = math.radians(cfg.joint_limit_margin_deg)
        self._q_lo = lo[7:] + margin
        self._q_hi = hi[7:] - margin
        self._v_max = cfg.velocity_limit_scale * plant.GetVelocityUpperLimits()[6:]
        self._frames = named_frames(robot)
        nv = self.nv
        self._osqp = osqp.OSQP()
        self._pattern = CscPattern(np.triu(np.ones((nv, nv), dtype=bool)))
        self._lb = np.full(nv, -INF)
        self._ub = np.full(nv, INF)
        self._osqp.setup(P=self._pattern.matrix(np.eye(nv) + 1e-12), q=np.zeros(nv), A=sp.identity(nv, format="csc"),
                         l=self._lb, u=self._ub, verbose=False, eps_abs=1e-6, eps_rel=1e-6, polishing=True,
                         warm_starting=True, max_iter=2000, check_termination=5)
        self.osqp_calls = 0
        self.last_errors = np.zeros(6)
        self.sole_positions = [(0.0,) * 3, (0.0,) * 3]  # of the configuration of the last solve
        self._inv_dt = 1.0 / dt
        self._v_min = -self._v_max
        # the tasks, their rows of the stacked Jacobian J and weights w (each task writes its own, in place)
        self.tasks: list[IkTask] = build_tasks(cfg, robot)
        m = sum(t.size for t in self.tasks)
        self._J = np.zeros((m, nv))
        self._w = np.zeros(m)
        # per-tick buffers: w J, H, g and the velocity bounds
        self._w_col = self._w[:, None]
        self._WJ = np.empty((m, nv))
        self._H = np.empty((nv, nv))
        self._g = np.empty(nv)
        self._lo = np.empty(nv - 6)
        self._hi = np.empty(nv - 6)
        r = 0
        for task in self.tasks:
            task.bind(self, self._J[r : r + task.size], self._w[r : r + task.size])
            r += task.size
        self._row_tasks = [t for t in self.tasks if t.size > 0]
        self._direct_tasks = [t for t in self.tasks if type(t).add_to_qp is not IkTask.add_to_qp]
        self._targets = TickTargets()
        self._com_task = self.tasks[0]
        # static_torques: the CoM's, soles' and grippers' rows, the first of J
        loaded = [t for t in self.tasks if isinstance(t, (CoMTask, SoleTask, GripperTask))]
        assert loaded == self.tasks[: len(loaded)] and isinstance(self._com_task, CoMTask)
        self._loaded_rows = sum(t.size for t in loaded)

    def task(self, name: str) -> IkTask:
        """The task named ``name`` (KeyError naming the tasks there are if none)."""
        for t in self.tasks:
            if t.name == name:
                return t
        raise KeyError(f"no IK task named {name!r}; the tasks: {[t.name for t in self.tasks]}")

    # -------------------------------------------------------------------- kinematics
    def set_q(self, q: np.ndarray) -> None:
        self.plant.SetPositions(self.ctx, q)

    def frame_pose(self, name: str):
        X = self._frames[name].CalcPoseInWorld(self.ctx)
        return X.translation(), X.rotation().matrix()

    def com_jacobian(self) -> np.ndarray:
        """3 x nv Jacobian of the CoM velocity in world (the CoM task's: ``CoMTask.jacobian``)."""
        return self._com_task.jacobian()

    def com(self) -> np.ndarray:
        return self.plant.CalcCenterOfMassPositionInWorld(self.ctx)

    # -------------------------------------------------------------------- the QP
    def solve(self, q: np.ndarray, t: IkTargets) -> np.ndarray:
        """Joint velocities v (nv) for one tick from configuration q."""
        return self.solve_floats(q, t.com.tolist(), t.com_vel.tolist(), t.foot_pose.tolist(), t.foot_vel.tolist(),
                                 t.hand_pose.tolist(), [bool(a) for a in t.hand_active], float(t.base_yaw))

    def solve_floats(self, q: np.ndarray, com, com_vel, foot, foot_vel, hand, active, yaw: float) -> np.ndarray:
        """``solve`` with the targets as Python floats (the fields of ``IkTargets`` as nested lists): the task errors
        and feedback are float arithmetic per task, the Jacobians Drake's; H = J^T W J and g three numpy products."""
        self.plant.SetPositions(self.ctx, q)
        t = self._targets
        t.com, t.com_vel, t.foot, t.foot_vel, t.hand, t.active, t.yaw = com, com_vel, foot, foot_vel, hand, active, yaw
        rows = []
        for task in self._row_tasks:  # each writes its rows of J (and w) and gives its desired row velocities
            rows += task.update(q, t)
        J = self._J
        WJ = np.multiply(self._w_col, J, out=self._WJ)
        H = np.matmul(J.T, WJ, out=self._H)
        g = np.matmul(WJ.T, rows, out=self._g)
        for task in self._direct_tasks:  # terms of their own: the posture
            task.add_to_qp(H, g, q)
        # bounds over the tick: (limit - q) / dt within the velocity limits
        qj = q[7:]
        lo = np.subtract(self._q_lo, qj, out=self._lo)
        lo *= self._inv_dt
        np.maximum(lo, self._v_min, out=lo)
        hi = np.subtract(self._q_hi, qj, out=self._hi)
        hi *= self._inv_dt
        np.minimum(hi, self._v_max, out=hi)
        np.minimum(lo, hi, out=lo)  # a joint already beyond a limit may only move back
        _, v, info = dposv(H, g)  # H is symmetric positive definite (regularised): Cholesky
        if info != 0:
            v = np.linalg.solve(H, g)
        vj = v[6:]
        if self.always_osqp or np.count_nonzero(vj < lo - 1e-12) or np.count_nonzero(vj > hi + 1e-12):
            v = self._solve_bounded(H, g, lo, hi, v)
        return v

    def _solve_bounded(self, H, g, lo, hi, v0):
        self.osqp_calls += 1
        s = self._osqp._solver
        s.update_data_mat(P_x=self._pattern.data(H), P_i=None, A_x=None, A_i=None)
        self._lb[6:], self._ub[6:] = lo, hi
        s.update_data_vec(q=-g, l=self._lb, u=self._ub)
        s.warm_start(x=np.concatenate([v0[:6], clamp(v0[6:], lo, hi)]), y=None)
        s.solve()
        if s.info.status_val in (1, 2):
            v = s.solution.x.copy()
        else:  # never leave the limits, even if OSQP fails
            v = v0.copy()
        v[6:] = clamp(v[6:], lo, hi)
        return v

    def static_torques(self, foot_wrenches: np.ndarray, hand_wrenches: np.ndarray) -> np.ndarray:
        """-(tau_g + sum_c J_c^T W_c) (nv) at the configuration of the last ``solve``: the static part of inverse
        dynamics, the generalized forces that hold that configuration still under gravity and the given contact
        wrenches when those balance gravity (the QP's include the CoM acceleration, whose share falls on the
        unactuated base rows). ``foot_wrenches`` (2, 6) act on the soles, ``hand_wrenches`` (2, 6) on the grippers
        (world axes, moment about the frame origin, then force); the Jacobians are the solve's (an inactive hand's
        rows are zero), i.e. of the configuration before this tick's step (2 ms of joint motion earlier than the
        desired state sent with it)."""
        # gravity: tau_g = sum_i J_i^T m_i g = M J_com^T g, J_com being the CoM task's rows (exact, and free here:
        # no separate CalcGravityGeneralizedForces evaluation per tick); one product with the CoM's, soles' and
        # grippers' rows of J (its first)
        loads = np.concatenate((self._weight, np.ravel(foot_wrenches), np.ravel(hand_wrenches)))
        return -(self._J[: self._loaded_rows].T @ loads)

    def step(self, q: np.ndarray, t: IkTargets) -> tuple[np.ndarray, np.ndarray]:
        v = self.solve(q, t)
        return integrate_configuration(q, v, self.dt), v


