"""DifferentialIK: whole-body inverse kinematics on the "control robot", a multi-task weighted QP on joint velocities.

``WholeBodyIK`` holds its own plant context (kinematics only, no SceneGraph) and solves, each tick,

    min_v  sum_i w_i |J_i v - v_i*|^2 + w_post |v_joints - K_post (q_nom - q)|^2 + eps |v|^2
    s.t.   joint position limits over the tick (q + v dt within limits) and joint velocity limits,

with v the 38 generalized velocities including the floating base. Tasks (v_i* = feed-forward + K (target - current)):
CoM (3), both soles 6-D, both grippers 6-D (when the hand is in contact), base and torso orientation. The
equality-free optimum is computed by Cholesky; when it violates a bound, OSQP (set up once, updated, warm-started)
solves the bounded QP. The control robot is integrated with the floating base's quaternion advanced by the exact
exponential map.

The ``DifferentialIK`` LeafSystem keeps the control robot's configuration as discrete state and outputs its joint
positions and velocities to the plant's desired-state port (actuator order), and (``IkConfig.torque_feedforward``) the
joint servo's feed-forward torque for the plant's actuation port: the static torques -(tau_g + sum_c J_c^T W_c) of the
control robot's configuration under gravity, the QP's foot wrenches on the feet in contact and the (filtered) measured
hand wrenches. With PD alone the joints yield under load by torque / Kp (at the default Kp of 1e4 N m/rad a loaded
stance knee sags by milliradians, millimetres of CoM); the feed-forward makes the servo hold the IK's posture under
the planned loads, as the paper's stiff position-controlled robot does, without the stiffer gains that make
touchdowns harder.

Anchoring: the control robot is integrated open loop, while the real robot stands where its stance feet landed. The
offset delta (xy; z is not anchored: it would follow the soles' contact penetration; low-passed with
``anchor_period``) of the measured stance soles from the control robot's stance
soles says where the real robot is relative to the control robot. The world-frame targets are shifted into the
control robot's frame: CoM and hands by -delta; a swinging sole by -delta too (so that it lands where the plan puts it
in the world), and a sole keeps the shift it had at touchdown for its whole stance (a stance sole cannot move: changing
its shift would only squeeze the legs against each other). Small touchdown and slip errors then do not accumulate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp
from scipy.linalg.lapack import dposv
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem

from lomanip.config.controller import IkConfig
from lomanip.dcm_control import low_pass_gain, rate_gain
from lomanip.robot import FEET, HANDS, Jvrc
from lomanip.spatial import clamp, orientation_error

INF = 1e30


def feedback(out: np.ndarray, r: int, feedforward, error: np.ndarray, gain: float, limit: float) -> None:
    """out[r:r+3] = feedforward + gain * error, the feedback term scaled down to norm ``limit`` if longer (float
    arithmetic: a few numpy calls fewer per task). ``feedforward`` None means zero."""
    ex, ey, ez = error.tolist()
    n = gain * math.sqrt(ex * ex + ey * ey + ez * ez)
    k = gain * (limit / n) if n > limit else gain
    if feedforward is None:
        out[r : r + 3] = (k * ex, k * ey, k * ez)
    else:
        fx, fy, fz = feedforward.tolist()
        out[r : r + 3] = (fx + k * ex, fy + k * ey, fz + k * ez)


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z)."""
    return np.array(
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    )


def integrate_configuration(q: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
    """q (quaternion w x y z, position, joints) advanced by v (angular velocity in world, linear velocity in world,
    joint rates) over dt: the base rotation by the exact exponential map, then re-normalised."""
    out = q.copy()
    w = v[:3] * dt
    angle = math.sqrt(w @ w)
    if angle > 1e-12:
        s = math.sin(0.5 * angle) / angle
        dq = np.array([math.cos(0.5 * angle), w[0] * s, w[1] * s, w[2] * s])
        quat = quaternion_multiply(dq, q[:4])  # world-frame angular velocity: R_new = exp(w) R
        out[:4] = quat / math.sqrt(quat @ quat)
    out[4:7] = q[4:7] + v[3:6] * dt
    out[7:] = q[7:] + v[6:] * dt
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
    def __init__(self, robot: Jvrc, cfg: IkConfig, dt: float, q_nominal: np.ndarray, always_osqp: bool = False):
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
        self.sole_positions = np.zeros((2, 3))  # of the configuration of the last solve
        self._J = np.zeros((33, nv))
        self._target = np.zeros(33)
        self._w = np.zeros(33)  # task weights (rows as in solve); the hands' are set per tick (active or not)
        self._w[0:3] = cfg.weight_com
        self._w[3:15] = cfg.weight_foot
        self._w[27:30] = cfg.weight_base
        self._w[30:33] = cfg.weight_torso
        self._sole_frames = [self._frames[f"{s}_sole"] for s in FEET]
        self._gripper_frames = [self._frames[f"{s}_gripper"] for s in HANDS]
        self._upright_frames = [self._frames["base"], self._frames["torso"]]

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
        cfg = self.cfg
        self.set_q(q)
        J, target, w = self._J, self._target, self._w
        errors = self.last_errors
        vmax, wmax = cfg.max_feedback_speed, cfg.max_feedback_rate
        ctx, W, origin, kV = self.ctx, self._W, self._origin, JacobianWrtVariable.kV
        jac = self.plant.CalcJacobianSpatialVelocity
        # CoM (rows 0..2)
        J[0:3] = self.com_jacobian()
        e = t.com - self.com()
        errors[0] = math.sqrt(e @ e)
        feedback(target, 0, t.com_vel, e, self._k_com, vmax)
        # soles (rows 3..14) and grippers (rows 15..26): [angular; linear]
        for i in range(2):
            r = 3 + 6 * i
            frame = self._sole_frames[i]
            X = frame.CalcPoseInWorld(ctx)
            p = X.translation()
            self.sole_positions[i] = p
            J[r : r + 6] = jac(ctx, kV, frame, origin, W, W)
            e_p = t.foot_pose[i, :3] - p
            errors[1 + i] = math.sqrt(e_p @ e_p)
            feedback(target, r, t.foot_vel[i, 3:], orientation_error(t.foot_pose[i, 3:], X.rotation().matrix()),
                     self._k_foot, wmax)
            feedback(target, r + 3, t.foot_vel[i, :3], e_p, self._k_foot, vmax)
        for i in range(2):
            r = 15 + 6 * i
            if not t.hand_active[i]:
                w[r : r + 6] = 0.0
                J[r : r + 6] = 0.0
                target[r : r + 6] = 0.0
                continue
            frame = self._gripper_frames[i]
            X = frame.CalcPoseInWorld(ctx)
            J[r : r + 6] = jac(ctx, kV, frame, origin, W, W)
            e_p = t.hand_pose[i, :3] - X.translation()
            errors[3 + i] = math.sqrt(e_p @ e_p)
            feedback(target, r, None, orientation_error(t.hand_pose[i, 3:], X.rotation().matrix()), self._k_hand,
                     wmax)
            feedback(target, r + 3, None, e_p, self._k_hand, vmax)
            w[r : r + 6] = cfg.weight_hand
        # base and torso upright, facing the feet's mean yaw (rows 27..32)
        upright = (0.0, 0.0, t.base_yaw)
        for k, frame in enumerate(self._upright_frames):
            r = 27 + 3 * k
            J[r : r + 3] = jac(ctx, kV, frame, origin, W, W)[:3]
            feedback(target, r, None, orientation_error(upright, frame.CalcPoseInWorld(ctx).rotation().matrix()),
                     self._k_orientation, wmax)
        WJ = w[:, None] * J
        H = J.T @ WJ
        g = WJ.T @ target
        # posture regularisation on the joints
        wp = cfg.weight_posture
        H.flat[:: self.nv + 1] += self._diag  # posture weight on the joints, regularisation on all
        g[6:] += wp * self._k_posture * (self.q_nominal[7:] - q[7:])
        # bounds over the tick
        lo = np.maximum((self._q_lo - q[7:]) / self.dt, -self._v_max)
        hi = np.minimum((self._q_hi - q[7:]) / self.dt, self._v_max)
        lo = np.minimum(lo, hi)  # a joint already beyond a limit may only move back
        _, v, info = dposv(H, g)  # H is symmetric positive definite (regularised): Cholesky
        if info != 0:
            v = np.linalg.solve(H, g)
        vj = v[6:]
        if self.always_osqp or np.maximum(lo - vj, vj - hi).max() > 1e-12:
            v = self._solve_bounded(H, g, lo, hi, v)
        return v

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
        J = self._J
        # gravity: tau_g = sum_i J_i^T m_i g = M J_com^T g, J_com being the solve's rows 0..2 (exact, and free here:
        # no separate CalcGravityGeneralizedForces evaluation per tick)
        gen = J[0:3].T @ self._weight
        gen += J[3:15].T @ foot_wrenches.ravel() + J[15:27].T @ hand_wrenches.ravel()
        return -gen

    def step(self, q: np.ndarray, t: IkTargets) -> tuple[np.ndarray, np.ndarray]:
        v = self.solve(q, t)
        return integrate_configuration(q, v, self.dt), v


class DifferentialIK(LeafSystem):
    """Inputs: ``com_target`` 3, ``com_vel_target`` 3, ``com_acc_command`` 3 (the ST's c'^d, dc'^d, ddc^c),
    ``{left,right}_foot_pose`` 6 / ``_velocity`` 6 (foot damping commands), ``{left,right}_hand_pose`` 6,
    ``hands_active`` 2, ``{left,right}_sole_measured`` 6 (estimator), ``contact_phase`` 2,
    ``{left,right}_foot_wrench`` 6 (the QP's, world axes, moment about the sole centre, force) and ``hand_wrenches`` 18
    (world; per hand position, moment about it, force; acting on the robot) for the feed-forward (unconnected: zero).
    Outputs: ``desired_state`` 2 x 32 (joint q, v in actuator order, for the plant), ``q`` (control robot
    configuration), ``com_command`` 6 (the CoM position and velocity the CoM task tracked), ``task_errors`` 6 (CoM,
    soles, grippers position errors), ``anchor_offset`` 3, ``feedforward_torque`` 32 (actuator order; zero when
    ``torque_feedforward`` is off).

    ``IkConfig.com_mode``: 'integrate' tracks the CoM obtained by integrating the ST's ddc^c on the control robot
    (started from the target, so without feedback it reproduces c'^d); 'track' tracks c'^d, dc'^d directly.
    """

    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ()
    LOGGED_FULL = ("com_command", "task_errors", "anchor_offset")

    def __init__(self, robot: Jvrc, cfg: IkConfig, dt: float, q0: np.ndarray, q_nominal: np.ndarray,
                 com0: np.ndarray):
        super().__init__()
        self.ik = WholeBodyIK(robot, cfg, dt, q_nominal)
        self.cfg, self._dt = cfg, dt
        plant = robot.plant
        self._q_index = np.array([plant.GetJointByName(n).position_start() for n in robot.joint_names])
        self._v_index = np.array([plant.GetJointByName(n).velocity_start() for n in robot.joint_names])
        self._in = {}
        for name, n in (("com_target", 3), ("com_vel_target", 3), ("com_acc_command", 3), ("hands_active", 2)):
            self._in[name] = self.DeclareVectorInputPort(name, n)
        for side in FEET:
            self._in[f"{side}_foot_pose"] = self.DeclareVectorInputPort(f"{side}_foot_pose", 6)
            self._in[f"{side}_foot_velocity"] = self.DeclareVectorInputPort(f"{side}_foot_velocity", 6)
        for side in HANDS:
            self._in[f"{side}_hand_pose"] = self.DeclareVectorInputPort(f"{side}_hand_pose", 6)
        for side in FEET:
            self._in[f"{side}_sole_measured"] = self.DeclareVectorInputPort(f"{side}_sole_measured", 6)
        self._in["contact_phase"] = self.DeclareVectorInputPort("contact_phase", 2)
        for side in FEET:
            self._in[f"{side}_foot_wrench"] = self.DeclareVectorInputPort(f"{side}_foot_wrench", 6)
        self._in["hand_wrenches"] = self.DeclareVectorInputPort("hand_wrenches", 18)
        nq, nv = plant.num_positions(), plant.num_velocities()
        self._nq, self._nv = nq, nv
        # state: q, v, commanded CoM (position, velocity), task errors, anchor delta, per-sole shifts, contact flags,
        # the control robot's soles at the last solve and whether there was one (the anchor compares them with the
        # measured soles), the feed-forward torques
        nj = len(robot.joint_names)
        self._ff_start = nq + nv + 30  # the feed-forward torques (nj) close the state
        x0 = np.concatenate([q0, np.zeros(nv), com0, np.zeros(3), np.zeros(6), np.zeros(3), np.zeros(6), np.ones(2),
                             np.zeros(6), np.zeros(1), np.zeros(nj)])
        self._x = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        st = {self.discrete_state_ticket(self._x)}
        self.DeclareVectorOutputPort("desired_state", 2 * nj, self._calc_desired, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("q", nq, self._calc_q, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("com_command", 6, self._calc_com_cmd, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("task_errors", 6, self._calc_err, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("anchor_offset", 3, self._calc_anchor, prerequisites_of_calc=st)
        self.DeclareVectorOutputPort("feedforward_torque", nj, self._calc_ff, prerequisites_of_calc=st)
        self._foot_w = np.zeros((2, 6))
        self._hand_w = np.zeros((2, 6))
        self._foot = np.zeros((2, 6))
        self._foot_v = np.zeros((2, 6))
        self._hand = np.zeros((2, 6))

    def _split(self, x):
        nq, nv = self._nq, self._nv
        return x[:nq], x[nq : nq + nv], x[nq + nv : nq + nv + 3], x[nq + nv + 3 : nq + nv + 6]

    def _tail(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """(anchor delta (3), per-sole shifts (2, 3), previous contact flags (2), the control robot's soles at the last
        solve (2, 3), 1.0 once there was a solve) from the state."""
        o = self._nq + self._nv + 12
        return (x[o : o + 3], x[o + 3 : o + 9].reshape(2, 3), x[o + 9 : o + 11], x[o + 11 : o + 17].reshape(2, 3),
                x[o + 17])

    def _anchor(self, context, delta: np.ndarray, soles: np.ndarray, solved: float) -> np.ndarray:
        """Low-passed xy offset of the measured stance soles from the control robot's (``soles``, as of the last
        tick's solve: they do not move in stance)."""
        if self.cfg.anchor_period <= 0.0:
            return delta
        contact = self._in["contact_phase"].Eval(context) > 0.5
        if not contact.any() or solved < 0.5:
            return delta
        offset = np.zeros(3)
        for i, side in enumerate(FEET):
            if contact[i]:
                offset[:2] += self._in[f"{side}_sole_measured"].Eval(context)[:2] - soles[i, :2]
        offset /= contact.sum()
        return delta + low_pass_gain(self._dt, self.cfg.anchor_period) * (offset - delta)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._x).get_value()
        q, _, c_cmd, dc_cmd = self._split(x)
        delta_prev, shifts_prev, contact_prev, soles, solved = self._tail(x)
        delta = self._anchor(context, delta_prev, soles, solved)
        u = lambda name: self._in[name].Eval(context)  # noqa: E731
        c_t, dc_t = u("com_target"), u("com_vel_target")
        if self.cfg.com_mode == "integrate":
            com, com_vel = c_cmd.copy(), dc_cmd.copy()
            com[2], com_vel[2] = c_t[2], dc_t[2]
        else:
            com, com_vel = c_t, dc_t
        contact = u("contact_phase") > 0.5
        com = com - delta
        shifts = shifts_prev.copy()
        for i, side in enumerate(FEET):
            if not contact[i] or contact_prev[i] < 0.5:  # swinging, or touching down now: follow delta
                shifts[i] = delta
            self._foot[i] = u(f"{side}_foot_pose")
            self._foot_v[i] = u(f"{side}_foot_velocity")
            self._foot[i, :3] -= shifts[i]
        for i, side in enumerate(HANDS):
            self._hand[i] = u(f"{side}_hand_pose")
            self._hand[i, :3] -= delta
        yaw = math.atan2(math.sin(self._foot[0, 5]) + math.sin(self._foot[1, 5]),
                         math.cos(self._foot[0, 5]) + math.cos(self._foot[1, 5]))
        targets = IkTargets(com, com_vel, self._foot, self._foot_v, self._hand, u("hands_active") > 0.5, yaw)
        q_new, v = self.ik.step(q, targets)
        # the commanded CoM state for the next tick: integrate the ST's command acceleration
        acc = u("com_acc_command")
        dc_next = dc_cmd + self._dt * acc
        c_next = c_cmd + self._dt * dc_cmd + 0.5 * self._dt**2 * acc
        out = discrete_state.get_mutable_vector(self._x).get_mutable_value()
        nq, nv = self._nq, self._nv
        out[:nq] = q_new
        out[nq : nq + nv] = v
        out[nq + nv : nq + nv + 3] = c_next
        out[nq + nv + 3 : nq + nv + 6] = dc_next
        out[nq + nv + 6 : nq + nv + 12] = self.ik.last_errors
        o = nq + nv + 12
        out[o : o + 3] = delta
        out[o + 3 : o + 9] = shifts.ravel()
        out[o + 9 : o + 11] = contact
        out[o + 11 : o + 17] = self.ik.sole_positions.ravel()  # of the configuration this solve started from
        out[o + 17] = 1.0
        if self.cfg.torque_feedforward:
            out[self._ff_start :] = self._feedforward(context, contact)

    def _feedforward(self, context, contact) -> np.ndarray:
        """The joint servo's feed-forward (actuator order): the static torques of the control robot's configuration
        under gravity, the QP's foot wrenches (feet in contact) and the measured hand wrenches (unconnected: zero)."""
        for i, side in enumerate(FEET):
            port = self._in[f"{side}_foot_wrench"]
            self._foot_w[i] = port.Eval(context) if contact[i] and port.HasValue(context) else 0.0
        port = self._in["hand_wrenches"]
        if port.HasValue(context):
            h = port.Eval(context).reshape(2, 9)
            self._hand_w[:] = h[:, 3:]
        return self.ik.static_torques(self._foot_w, self._hand_w)[self._v_index]

    def _calc_desired(self, context, output):
        x = context.get_discrete_state(self._x).get_value()
        q, v, _, _ = self._split(x)
        o = output.get_mutable_value()
        n = self._q_index.size
        o[:n] = q[self._q_index]
        o[n:] = v[self._v_index]

    def _calc_q(self, context, output):
        output.get_mutable_value()[:] = self._split(context.get_discrete_state(self._x).get_value())[0]

    def _calc_com_cmd(self, context, output):
        _, _, c, dc = self._split(context.get_discrete_state(self._x).get_value())
        output.get_mutable_value()[:] = np.concatenate([c, dc])

    def _calc_err(self, context, output):
        x = context.get_discrete_state(self._x).get_value()
        output.get_mutable_value()[:] = x[self._nq + self._nv + 6 : self._nq + self._nv + 12]

    def _calc_ff(self, context, output):
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[self._ff_start :]

    def _calc_anchor(self, context, output):
        output.get_mutable_value()[:] = self._tail(context.get_discrete_state(self._x).get_value())[0]
