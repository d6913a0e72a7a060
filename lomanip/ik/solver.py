"""The whole-body differential IK on the "control robot": a multi-task weighted QP on joint velocities.

``WholeBodyIK`` holds its own plant context (kinematics only, no SceneGraph) and solves, each tick,

    min_v  sum_i w_i |J_i v - v_i*|^2 + w_post |v_joints - K_post (q_nom - q)|^2 + eps |v|^2
    s.t.   joint position limits over the tick (q + v dt within limits) and joint velocity limits,

with v the generalized velocities including the floating base. Tasks (v_i* = feed-forward + K (target - current)):
CoM (3), both soles 6-D, both grippers 6-D (when the hand is in contact), base and torso orientation. The
equality-free optimum is computed by Cholesky; when it violates a bound, OSQP (set up once, updated, warm-started)
solves the bounded QP. The control robot is integrated with the floating base's quaternion advanced by the exact
exponential map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp
from pydrake.multibody.tree import JacobianWrtVariable
from scipy.linalg.lapack import dposv

from lomanip.config.controller import IkConfig
from lomanip.dcm_control import rate_gain
from lomanip.layouts import FEET, HANDS
from lomanip.robot.plant import Robot
from lomanip.spatial import clamp, orientation_error_floats, quaternion_rows

INF = 1e30
_ZERO3 = (0.0, 0.0, 0.0)
_ZERO6 = (0.0,) * 6


def feedback(feedforward, error, gain: float, limit: float) -> tuple:
    """feedforward + gain * error (3 floats each), the feedback term scaled down to norm ``limit`` if longer (float
    arithmetic: no numpy call per task)."""
    ex, ey, ez = error
    n = gain * math.sqrt(ex * ex + ey * ey + ez * ez)
    k = gain * (limit / n) if n > limit else gain
    fx, fy, fz = feedforward
    return fx + k * ex, fy + k * ey, fz + k * ez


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
    def __init__(self, robot: Robot, cfg: IkConfig, dt: float, q_nominal: np.ndarray, always_osqp: bool = False):
        self.robot, self.cfg, self.dt = robot, cfg, dt
        self.always_osqp = always_osqp
        plant = robot.plant
        self.plant = plant
        self.ctx = plant.CreateDefaultContext()
        self.nv = plant.num_velocities()
        self.nq = plant.num_positions()
        self.q_nominal = np.asarray(q_nominal, float).copy()
        self._W = plant.world_frame()
        self._origin = np.zeros(3)
        bases = [plant.get_body(i) for i in plant.GetFloatingBaseBodies()]
        if len(bases) != 1 or bases[0].floating_velocities_start_in_v() != 0:
            raise ValueError("WholeBodyIK: the control plant must hold one free body, the robot's floating base, with "
                             "its velocities first (the CoM Jacobian reads the mass matrix's base rows)")
        self._inv_mass = 1.0 / plant.CalcTotalMass(self.ctx)
        self._weight = plant.CalcTotalMass(self.ctx) * plant.gravity_field().gravity_vector()  # M g, world
        lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        margin = math.radians(cfg.joint_limit_margin_deg)
        self._q_lo = lo[7:] + margin
        self._q_hi = hi[7:] - margin
        self._v_max = cfg.velocity_limit_scale * plant.GetVelocityUpperLimits()[6:]
        self._frames = {
            **{f"{s}_sole": robot.sole_frames[s] for s in FEET},
            **{f"{s}_gripper": robot.gripper_frames[s] for s in HANDS},
            "base": robot.base_body.body_frame(),
            "torso": robot.torso_frame,
        }
        nv = self.nv
        # task feedback gains as per-second rates exact over one tick (rate_gain): a task error decays by
        # exp(-K dt) per tick, the time constant 1 / K at every controller period
        self._k_com, self._k_foot, self._k_hand, self._k_orientation, self._k_posture = (
            rate_gain(g, dt) for g in (cfg.gain_com, cfg.gain_foot, cfg.gain_hand, cfg.gain_orientation,
                                       cfg.gain_posture))
        self._diag = np.full(nv, cfg.regularization)
        self._diag[6:] += cfg.weight_posture
        self._osqp = osqp.OSQP()
        pmask = np.triu(np.ones((nv, nv), dtype=bool))
        rows, cols = np.nonzero(pmask)
        order = np.lexsort((rows, cols))
        self._prow, self._pcol = rows[order], cols[order]
        P0 = sp.csc_matrix((np.eye(nv)[self._prow, self._pcol] + 1e-12, (self._prow, self._pcol)), shape=(nv, nv))
        P0.sort_indices()
        self._lb = np.full(nv, -INF)
        self._ub = np.full(nv, INF)
        self._osqp.setup(P=P0, q=np.zeros(nv), A=sp.identity(nv, format="csc"), l=self._lb, u=self._ub,
                         verbose=False, eps_abs=1e-6, eps_rel=1e-6, polishing=True, warm_starting=True,
                         max_iter=2000, check_termination=5)
        self.osqp_calls = 0
        self.last_errors = np.zeros(6)
        self._J = np.zeros((33, nv))
        self._hand_rows = [True, True]  # whether a hand's rows of J and w may be non-zero
        self._J[27:30, 0:3] = np.eye(3)  # the base's angular velocity is v[0:3] (world): constant rows
        self.sole_positions = [(0.0,) * 3, (0.0,) * 3]  # of the configuration of the last solve
        self._inv_dt = 1.0 / dt
        self._v_min = -self._v_max
        self._posture_gain = cfg.weight_posture * self._k_posture
        self._w = np.zeros(33)  # task weights (rows as in solve); the hands' are set per tick (active or not)
        self._w[0:3] = cfg.weight_com
        self._w[3:15] = cfg.weight_foot
        self._w[27:30] = cfg.weight_base
        self._w[30:33] = cfg.weight_torso
        self._sole_frames = [self._frames[f"{s}_sole"] for s in FEET]
        self._gripper_frames = [self._frames[f"{s}_gripper"] for s in HANDS]
        self._torso_frame = self._frames["torso"]

    # -------------------------------------------------------------------- kinematics
    def set_q(self, q: np.ndarray) -> None:
        self.plant.SetPositions(self.ctx, q)

    def frame_pose(self, name: str):
        X = self._frames[name].CalcPoseInWorld(self.ctx)
        return X.translation(), X.rotation().matrix()

    def com_jacobian(self) -> np.ndarray:
        """3 x nv Jacobian of the CoM velocity in world. The mass matrix rows of the floating base's translational
        velocity (v[3:6], in world) are the total linear momentum's: M J_com. Exact, and the composite-body mass
        matrix is cheaper than Drake's body-by-body CalcJacobianCenterOfMassTranslationalVelocity."""
        return self.plant.CalcMassMatrix(self.ctx)[3:6] * self._inv_mass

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
        cfg = self.cfg
        plant, ctx = self.plant, self.ctx
        plant.SetPositions(ctx, q)
        J, w = self._J, self._w
        errors = self.last_errors
        vmax, wmax = cfg.max_feedback_speed, cfg.max_feedback_rate
        W, origin, kV = self._W, self._origin, JacobianWrtVariable.kV
        jac = plant.CalcJacobianSpatialVelocity
        k_foot, k_hand, k_ori = self._k_foot, self._k_hand, self._k_orientation
        # CoM (rows 0..2)
        J[0:3] = plant.CalcMassMatrix(ctx)[3:6]
        J[0:3] *= self._inv_mass  # com_jacobian()
        cx, cy, cz = plant.CalcCenterOfMassPositionInWorld(ctx).tolist()
        tx, ty, tz = com
        e = (tx - cx, ty - cy, tz - cz)
        errors[0] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        rows = list(feedback(com_vel, e, self._k_com, vmax))
        # soles (rows 3..14) and grippers (rows 15..26): [angular; linear]
        for i in range(2):
            r = 3 + 6 * i
            frame = self._sole_frames[i]
            m = frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist()
            J[r : r + 6] = jac(ctx, kV, frame, origin, W, W)
            p = (m[0][3], m[1][3], m[2][3])
            self.sole_positions[i] = p
            tp, tv = foot[i], foot_vel[i]
            e = (tp[0] - p[0], tp[1] - p[1], tp[2] - p[2])
            errors[1 + i] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            rows += feedback(tv[3:], orientation_error_floats(tp[3:], m), k_foot, wmax)
            rows += feedback(tv[:3], e, k_foot, vmax)
        for i in range(2):
            r = 15 + 6 * i
            if not active[i]:
                if self._hand_rows[i]:  # zero the rows once, when the hand leaves contact
                    w[r : r + 6] = 0.0
                    J[r : r + 6] = 0.0
                    self._hand_rows[i] = False
                rows += _ZERO6
                continue
            frame = self._gripper_frames[i]
            m = frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist()
            J[r : r + 6] = jac(ctx, kV, frame, origin, W, W)
            tp = hand[i]
            e = (tp[0] - m[0][3], tp[1] - m[1][3], tp[2] - m[2][3])
            errors[3 + i] = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            rows += feedback(_ZERO3, orientation_error_floats(tp[3:], m), k_hand, wmax)
            rows += feedback(_ZERO3, e, k_hand, vmax)
            w[r : r + 6] = cfg.weight_hand
            self._hand_rows[i] = True
        # base and torso upright, facing the feet's mean yaw (rows 27..32); the floating base's angular velocity is
        # v[0:3] in world, so its rows of J are constant (set in __init__)
        upright = (0.0, 0.0, yaw)
        rows += feedback(_ZERO3, orientation_error_floats(upright, self._base_rotation(q)), k_ori, wmax)
        frame = self._torso_frame
        J[30:33] = jac(ctx, kV, frame, origin, W, W)[:3]
        rows += feedback(_ZERO3, orientation_error_floats(upright, frame.CalcPoseInWorld(ctx).GetAsMatrix4().tolist()),
                         k_ori, wmax)
        WJ = w[:, None] * J
        H = J.T @ WJ
        g = WJ.T @ rows
        # posture regularisation on the joints
        H.flat[:: self.nv + 1] += self._diag  # posture weight on the joints, regularisation on all
        qj = q[7:]
        g[6:] += self._posture_gain * (self.q_nominal[7:] - qj)
        # bounds over the tick
        lo = np.maximum((self._q_lo - qj) * self._inv_dt, self._v_min)
        hi = np.minimum((self._q_hi - qj) * self._inv_dt, self._v_max)
        np.minimum(lo, hi, out=lo)  # a joint already beyond a limit may only move back
        _, v, info = dposv(H, g)  # H is symmetric positive definite (regularised): Cholesky
        if info != 0:
            v = np.linalg.solve(H, g)
        vj = v[6:]
        if self.always_osqp or np.count_nonzero(vj < lo - 1e-12) or np.count_nonzero(vj > hi + 1e-12):
            v = self._solve_bounded(H, g, lo, hi, v)
        return v

    @staticmethod
    def _base_rotation(q: np.ndarray) -> tuple:
        """Rows of the floating base's rotation matrix from its quaternion q[0:4] (w, x, y, z; unit)."""
        return quaternion_rows(*q[:4].tolist())

    def _solve_bounded(self, H, g, lo, hi, v0):
        self.osqp_calls += 1
        s = self._osqp._solver
        s.update_data_mat(P_x=H[self._prow, self._pcol], P_i=None, A_x=None, A_i=None)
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
        # gravity: tau_g = sum_i J_i^T m_i g = M J_com^T g, J_com being the solve's rows 0..2 (exact, and free here:
        # no separate CalcGravityGeneralizedForces evaluation per tick); one product with rows 0..26 of J
        loads = np.concatenate((self._weight, np.ravel(foot_wrenches), np.ravel(hand_wrenches)))
        return -(self._J[:27].T @ loads)

    def step(self, q: np.ndarray, t: IkTargets) -> tuple[np.ndarray, np.ndarray]:
        v = self.solve(q, t)
        return integrate_configuration(q, v, self.dt), v


