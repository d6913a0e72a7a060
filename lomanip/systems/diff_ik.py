"""DifferentialIK: the whole-body differential IK (``lomanip.ik.WholeBodyIK``) on the "control robot" as a block.

The block keeps the control robot's configuration as discrete state and outputs its joint positions and velocities to
the plant's desired-state port (actuator order), and (``IkConfig.torque_feedforward``) the joint servo's feed-forward
torque for the plant's actuation port: the static torques -(tau_g + sum_c J_c^T W_c) of the control robot's
configuration under gravity, the QP's foot wrenches on the feet in contact and the (filtered) measured hand wrenches.
With PD alone the joints yield under load by torque / Kp (at the default Kp of 1e4 N m/rad a loaded stance knee sags by
milliradians, millimetres of CoM); the feed-forward makes the servo hold the IK's posture under the planned loads, as
the paper's stiff position-controlled robot does, without the stiffer gains that make touchdowns harder.

Anchoring: the control robot is integrated open loop, while the real robot stands where its stance feet landed. The
offset delta (xy; z is not anchored: it would follow the soles' contact penetration; low-passed with
``anchor_period``) of the measured stance soles from the control robot's stance soles says where the real robot is
relative to the control robot. The world-frame targets are shifted into the control robot's frame: CoM and hands by
-delta; a swinging sole by -delta too (so that it lands where the plan puts it in the world), and a sole keeps the
shift it had at touchdown for its whole stance (a stance sole cannot move: changing its shift would only squeeze the
legs against each other). Small touchdown and slip errors then do not accumulate.
"""

from __future__ import annotations

import math

import numpy as np

from lomanip.config.controller import IkConfig
from lomanip.dcm_control import low_pass_floats, low_pass_gain
from lomanip.ik import WholeBodyIK, integrate_configuration
from lomanip.layouts import FEET, HANDS, hand_wrench_triples
from lomanip.robot.plant import Robot
from lomanip.systems.block import Block

_ZERO6 = (0.0,) * 6


class DifferentialIK(Block):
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
    State: the control robot's ``q``, ``v``; the CoM command (position, velocity: the ST's ddc^c integrated), this
    tick's task errors, the anchor offset, each sole's shift, the contact flags and the control robot's soles as of
    the last solve (``solved`` once there was one), the feed-forward torques.

    ``IkConfig.com_mode``: 'integrate' tracks the CoM obtained by integrating the ST's ddc^c on the control robot
    (started from the target, so without feedback it reproduces c'^d); 'track' tracks c'^d, dc'^d directly.
    """

    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ()
    LOGGED_FULL = ("com_command", "task_errors", "anchor_offset")

    def __init__(self, robot: Robot, cfg: IkConfig, dt: float, q0: np.ndarray, q_nominal: np.ndarray,
                 com0: np.ndarray):
        super().__init__()
        self.ik = WholeBodyIK(robot, cfg, dt, q_nominal)
        self.cfg, self._dt = cfg, dt
        plant = robot.plant
        self._q_index = np.array([plant.GetJointByName(n).position_start() for n in robot.joint_names])
        self._v_index = np.array([plant.GetJointByName(n).velocity_start() for n in robot.joint_names])
        self._anchor_gain = low_pass_gain(dt, cfg.anchor_period)
        nq, nv, nj = plant.num_positions(), plant.num_velocities(), len(robot.joint_names)
        inputs = {"com_target": 3, "com_vel_target": 3, "com_acc_command": 3, "hands_active": 2}
        inputs |= {f"{s}_foot_pose": 6 for s in FEET} | {f"{s}_foot_velocity": 6 for s in FEET}
        inputs |= {f"{s}_hand_pose": 6 for s in HANDS} | {f"{s}_sole_measured": 6 for s in FEET}
        inputs |= {"contact_phase": 2} | {f"{s}_foot_wrench": 6 for s in FEET} | {"hand_wrenches": 18}
        state = {"q": q0, "v": nv, "com_command": np.concatenate([com0, np.zeros(3)]), "task_errors": 6,
                 "anchor_offset": 3, "sole_shifts": 6, "contact": np.ones(2), "soles": 6, "solved": 1,
                 "feedforward_torque": nj}
        outputs = {"desired_state": 2 * nj, "q": nq, "com_command": 6, "task_errors": 6, "anchor_offset": 3,
                   "feedforward_torque": nj}
        self.declare(inputs=inputs, state=state, outputs=outputs, period=dt, depends=("state",),
                     views={"state": "array", "outputs": "array"})
        # every output is state: the indices into the state vector of each output value, by name (one gather a tick)
        xs, ys = self.state_layout, self.output_layouts["outputs"]
        of = {"desired_state": np.concatenate([self._q_index + xs["q"].start, self._v_index + xs["v"].start])}
        self._gather = np.concatenate([of[n] if n in of else np.arange(xs[n].start, xs[n].stop) for n in ys])

    def _anchor(self, delta: list, soles: list, solved: float, contact: list, u) -> list:
        """Low-passed xy offset of the measured stance soles from the control robot's (``soles``, as of the last
        tick's solve: they do not move in stance)."""
        n = contact[0] + contact[1]
        if self.cfg.anchor_period <= 0.0 or n == 0 or solved < 0.5:
            return delta
        ox = oy = 0.0
        for i, measured in enumerate((u.left_sole_measured, u.right_sole_measured)):
            if contact[i]:
                ox += measured[0] - soles[3 * i]
                oy += measured[1] - soles[3 * i + 1]
        return low_pass_floats(delta, (ox / n, oy / n, 0.0), self._anchor_gain)

    def update(self, context, u, x, x_next):
        dt = self._dt
        q = x.q
        c_cmd, dc_cmd = x.com_command[:3].tolist(), x.com_command[3:].tolist()
        shifts = [x.sole_shifts[:3].tolist(), x.sole_shifts[3:].tolist()]
        contact_prev = x.contact.tolist()
        contact = [c > 0.5 for c in u.contact_phase]
        delta = self._anchor(x.anchor_offset.tolist(), x.soles.tolist(), x.solved, contact, u)
        c_t, dc_t = u.com_target, u.com_vel_target
        if self.cfg.com_mode == "integrate":
            com, com_vel = [c_cmd[0], c_cmd[1], c_t[2]], [dc_cmd[0], dc_cmd[1], dc_t[2]]
        else:
            com, com_vel = c_t, dc_t
        com = [com[0] - delta[0], com[1] - delta[1], com[2] - delta[2]]
        foot = []
        for i, f in enumerate((u.left_foot_pose, u.right_foot_pose)):
            if not contact[i] or contact_prev[i] < 0.5:  # swinging, or touching down now: follow delta
                shifts[i] = delta
            sh = shifts[i]
            foot.append([f[0] - sh[0], f[1] - sh[1], f[2] - sh[2], f[3], f[4], f[5]])
        foot_vel = [u.left_foot_velocity, u.right_foot_velocity]
        hand = [[h[0] - delta[0], h[1] - delta[1], h[2] - delta[2], h[3], h[4], h[5]]
                for h in (u.left_hand_pose, u.right_hand_pose)]
        yaw = math.atan2(math.sin(foot[0][5]) + math.sin(foot[1][5]), math.cos(foot[0][5]) + math.cos(foot[1][5]))
        active = [a > 0.5 for a in u.hands_active]
        ik = self.ik
        v = ik.solve_floats(q, com, com_vel, foot, foot_vel, hand, active, yaw)
        x_next.q = integrate_configuration(q, v, dt)
        x_next.v = v
        # the commanded CoM state for the next tick: integrate the ST's command acceleration
        acc = u.com_acc_command
        h2 = 0.5 * dt * dt
        x_next.com_command = ([c_cmd[k] + dt * dc_cmd[k] + h2 * acc[k] for k in range(3)]
                              + [dc_cmd[k] + dt * acc[k] for k in range(3)])
        x_next.task_errors = ik.last_errors
        x_next.anchor_offset = delta
        x_next.sole_shifts = shifts[0] + shifts[1]
        x_next.contact = [float(contact[0]), float(contact[1])]
        # of the configuration this solve started from: the soles the next tick's anchor compares
        x_next.soles = list(ik.sole_positions[0]) + list(ik.sole_positions[1])
        x_next.solved = 1.0
        if self.cfg.torque_feedforward:
            x_next.feedforward_torque = self._feedforward(u, contact)

    def _feedforward(self, u, contact: list) -> np.ndarray:
        """The joint servo's feed-forward (actuator order): the static torques of the control robot's configuration
        under gravity, the QP's foot wrenches (feet in contact) and the measured hand wrenches."""
        feet = [w for i, wrench in enumerate((u.left_foot_wrench, u.right_foot_wrench))
                for w in (wrench if contact[i] else _ZERO6)]
        hands = [n + f for _, n, f in hand_wrench_triples(u.hand_wrenches)]  # moment, force per hand
        return self.ik.static_torques(feet, hands)[self._v_index]

    def calc(self, context, u, x, y):
        np.take(x.array, self._gather, out=y.array)  # desired_state (the joints' q, v), q, com_command, ...: state
