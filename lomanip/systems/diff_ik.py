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

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lomanip.config.controller import IkConfig
from lomanip.dcm_control import low_pass_floats, low_pass_gain
from lomanip.ik import WholeBodyIK, integrate_configuration
from lomanip.layouts import FEET, HANDS, hand_wrench_triples
from lomanip.robot.plant import Robot
from lomanip.systems.bundle import declare_inputs

TAIL = 30  # DifferentialIK's state after q and v (``DifferentialIK._tail``)
_ZERO6 = (0.0,) * 6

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
