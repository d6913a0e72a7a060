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
from lomanip.dcm_control import low_pass_floats, low_pass_gain, rate_gain
from lomanip.dynamics import hand_wrench_triples
from lomanip.robot import FEET, HANDS, Robot
from lomanip.spatial import clamp, orientation_error_floats, quaternion_rows
from lomanip.systems.bundle import declare_inputs

INF = 1e30
_ZERO3 = (0.0, 0.0, 0.0)
_ZERO6 = (0.0,) * 6
TAIL = 30  # DifferentialIK's state after q and v (``DifferentialIK._tail``)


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


class DifferentialIK(LeafSystem):
    """Inputs (named ports of the block, ``as_block``; one multiplexed vector for the LeafSystem): ``com_target`` 3,
    ``com_vel_target`` 3, ``com_acc_command`` 3 (the ST's c'^d, dc'^d, ddc^c), ``{left,right}_foot_pose`` 6 /
    ``_velocity`` 6 (foot damping commands), ``{left,right}_hand_pose`` 6, ``hands_active`` 2,
    ``{left,right}_sole_measured`` 6 (estimator), ``contact_phase`` 2, ``{left,right}_foot_wrench`` 6 (the QP's, world
    axes, moment about the sole centre, force) and ``hand_wrenches`` 18 (world; per hand position, moment about it,
    force; acting on the robot) for the feed-forward.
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
    INPUTS = {
        "com_target": 3, "com_vel_target": 3, "com_acc_command": 3, "hands_active": 2,
        "left_foot_pose": 6, "left_foot_velocity": 6, "right_foot_pose": 6, "right_foot_velocity": 6,
        "left_hand_pose": 6, "right_hand_pose": 6, "left_sole_measured": 6, "right_sole_measured": 6,
        "contact_phase": 2, "left_foot_wrench": 6, "right_foot_wrench": 6, "hand_wrenches": 18,
    }

    def __init__(self, robot: Robot, cfg: IkConfig, dt: float, q0: np.ndarray, q_nominal: np.ndarray,
                 com0: np.ndarray):
        super().__init__()
        self.ik = WholeBodyIK(robot, cfg, dt, q_nominal)
        self.cfg, self._dt = cfg, dt
        plant = robot.plant
        self._q_index = np.array([plant.GetJointByName(n).position_start() for n in robot.joint_names])
        self._v_index = np.array([plant.GetJointByName(n).velocity_start() for n in robot.joint_names])
        self._lay, self._inputs = declare_inputs(self, self.INPUTS)
        self._anchor_gain = low_pass_gain(dt, cfg.anchor_period)
        nq, nv = plant.num_positions(), plant.num_velocities()
        self._nq, self._nv = nq, nv
        # state: q, v, then TAIL: the commanded CoM (position, velocity), task errors, anchor delta, per-sole shifts,
        # contact flags, the control robot's soles at the last solve and whether there was one (the anchor compares
        # them with the measured soles); the feed-forward torques close the state
        nj = len(robot.joint_names)
        self._ff_start = nq + nv + TAIL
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

    def _tail(self, x: np.ndarray) -> list:
        """The state after q and v as floats: [c_cmd 3, dc_cmd 3, task errors 6, anchor delta 3, sole shifts 2 x 3,
        previous contact flags 2, the control robot's soles at the last solve 2 x 3, 1.0 once there was a solve]."""
        o = self._nq + self._nv
        return x[o : o + TAIL].tolist()

    def _anchor(self, delta: list, soles: tuple, solved: float, contact: list, u: list) -> list:
        """Low-passed xy offset of the measured stance soles from the control robot's (``soles``, as of the last
        tick's solve: they do not move in stance)."""
        n = contact[0] + contact[1]
        if self.cfg.anchor_period <= 0.0 or n == 0 or solved < 0.5:
            return delta
        ox = oy = 0.0
        for i, side in enumerate(FEET):
            if contact[i]:
                m = u[self._lay[f"{side}_sole_measured"]]
                ox += m[0] - soles[i][0]
                oy += m[1] - soles[i][1]
        return low_pass_floats(delta, (ox / n, oy / n, 0.0), self._anchor_gain)

    def _update(self, context, discrete_state):
        lay, dt = self._lay, self._dt
        x = context.get_discrete_state(self._x).get_value()
        nq, o = self._nq, self._nq + self._nv
        q = x[:nq]
        tail = self._tail(x)
        c_cmd, dc_cmd, delta_prev = tail[0:3], tail[3:6], tail[12:15]
        shifts = [tail[15:18], tail[18:21]]
        contact_prev, soles, solved = tail[21:23], (tail[23:26], tail[26:29]), tail[29]
        u = self._inputs.Eval(context).tolist()
        contact = [c > 0.5 for c in u[lay["contact_phase"]]]
        delta = self._anchor(delta_prev, soles, solved, contact, u)
        c_t, dc_t = u[lay["com_target"]], u[lay["com_vel_target"]]
        if self.cfg.com_mode == "integrate":
            com, com_vel = [c_cmd[0], c_cmd[1], c_t[2]], [dc_cmd[0], dc_cmd[1], dc_t[2]]
        else:
            com, com_vel = c_t, dc_t
        com = [com[0] - delta[0], com[1] - delta[1], com[2] - delta[2]]
        foot, foot_vel, hand = [], [], []
        for i, side in enumerate(FEET):
            if not contact[i] or contact_prev[i] < 0.5:  # swinging, or touching down now: follow delta
                shifts[i] = delta
            f, sh = u[lay[f"{side}_foot_pose"]], shifts[i]
            foot.append([f[0] - sh[0], f[1] - sh[1], f[2] - sh[2], f[3], f[4], f[5]])
            foot_vel.append(u[lay[f"{side}_foot_velocity"]])
        for side in HANDS:
            h = u[lay[f"{side}_hand_pose"]]
            hand.append([h[0] - delta[0], h[1] - delta[1], h[2] - delta[2], h[3], h[4], h[5]])
        yaw = math.atan2(math.sin(foot[0][5]) + math.sin(foot[1][5]), math.cos(foot[0][5]) + math.cos(foot[1][5]))
        active = [a > 0.5 for a in u[lay["hands_active"]]]
        v = self.ik.solve_floats(q, com, com_vel, foot, foot_vel, hand, active, yaw)
        q_new = integrate_configuration(q, v, dt)
        # the commanded CoM state for the next tick: integrate the ST's command acceleration
        acc = u[lay["com_acc_command"]]
        h2 = 0.5 * dt * dt
        c_next = [c_cmd[k] + dt * dc_cmd[k] + h2 * acc[k] for k in range(3)]
        dc_next = [dc_cmd[k] + dt * acc[k] for k in range(3)]
        out = discrete_state.get_mutable_vector(self._x).get_mutable_value()
        out[:nq] = q_new
        out[nq:o] = v
        ik = self.ik
        # of the configuration this solve started from: the soles the next tick's anchor compares
        out[o : o + TAIL] = (c_next + dc_next + ik.last_errors.tolist() + delta + shifts[0] + shifts[1]
                             + [float(contact[0]), float(contact[1])] + list(ik.sole_positions[0])
                             + list(ik.sole_positions[1]) + [1.0])
        if self.cfg.torque_feedforward:
            out[self._ff_start :] = self._feedforward(u, contact)

    def _feedforward(self, u: list, contact: list) -> np.ndarray:
        """The joint servo's feed-forward (actuator order): the static torques of the control robot's configuration
        under gravity, the QP's foot wrenches (feet in contact) and the measured hand wrenches."""
        lay = self._lay
        feet = [w for i, side in enumerate(FEET) for w in (u[lay[f"{side}_foot_wrench"]] if contact[i] else _ZERO6)]
        hands = [n + f for _, n, f in hand_wrench_triples(u[lay["hand_wrenches"]])]  # moment, force per hand
        return self.ik.static_torques(feet, hands)[self._v_index]

    def _calc_desired(self, context, output):
        x = context.get_discrete_state(self._x).get_value()
        o = output.get_mutable_value()
        n = self._q_index.size
        o[:n] = x[self._q_index]
        o[n:] = x[self._nq + self._v_index]

    def _calc_q(self, context, output):
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[: self._nq]

    def _calc_com_cmd(self, context, output):
        o = self._nq + self._nv
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[o : o + 6]

    def _calc_err(self, context, output):
        o = self._nq + self._nv
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[o + 6 : o + 12]

    def _calc_ff(self, context, output):
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[self._ff_start :]

    def _calc_anchor(self, context, output):
        o = self._nq + self._nv
        output.get_mutable_value()[:] = context.get_discrete_state(self._x).get_value()[o + 12 : o + 15]
