"""HandImpedanceControl: the hands comply with the error between measured and planned hand wrenches (Fig. 1).

Per hand, in its (reference) hand frame, a second-order impedance on the pose offset p = (rotation vector, position):
    M ddp + D dp + K p = K_f (w_measured - w_reference),
with LocomanipController's values (M = 2 / 10, D = 200 / 1000, K = 200 / 1000, K_f = 0 / 1 for angular / linear, the
measured wrench low-passed with 0.05 s). A steady force error e gives the steady offset K_f e / K: a hand pushed back
harder than planned gives way. The hand pose command is the reference pose moved by p (the impedance discretised
exactly at the controller period, its wrench error held over the tick).

Inputs: ``{left,right}_hand_pose`` 6 (reference, world xyz rpy), ``{left,right}_hand_wrench`` 6 (planned, world,
moment then force), ``hand_wrenches`` 18 (measured, world: per hand position, moment, force), ``hands_active`` 2.
Outputs: ``{left,right}_hand_pose_command`` 6, ``offsets`` 12 (p of each hand, hand frame).
State: per hand (left then right) the offset p, its rate dp and the filtered measured wrench (moment, force).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from lomanip.config.controller import HandImpedanceConfig
from lomanip.dcm_control import low_pass_step
from lomanip.layouts import HANDS, unpack_hand_wrenches
from lomanip.spatial import clamp, rotation_exp, rotation_rpy, rpy_from_rotation
from lomanip.systems.block import Block


def impedance_gains(cfg: HandImpedanceConfig) -> tuple[np.ndarray, ...]:
    """(M, D, K, K_f) as 6-vectors (angular first)."""
    return tuple(np.asarray(getattr(cfg, n), float) for n in ("mass", "damper", "spring", "wrench_gain"))


def impedance_transition(cfg: HandImpedanceConfig, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad (6, 2, 2), Bd (6, 2)): per axis, the exact discretisation over dt of M ddp + D dp + K p = K_f e with e held
    over the tick, (p, dp)[k+1] = Ad (p, dp)[k] + Bd e[k]: the impedance's response is the same at every controller
    period (K > 0, so A is invertible and Bd = A^-1 (Ad - I) B)."""
    M, D, K, Kf = impedance_gains(cfg)
    Ad, Bd = np.zeros((6, 2, 2)), np.zeros((6, 2))
    for j in range(6):
        A = np.array([[0.0, 1.0], [-K[j] / M[j], -D[j] / M[j]]])
        Ad[j] = scipy.linalg.expm(A * dt)
        Bd[j] = np.linalg.solve(A, (Ad[j] - np.eye(2)) @ np.array([0.0, Kf[j] / M[j]]))
    return Ad, Bd


def impedance_step(cfg: HandImpedanceConfig, transition: tuple, p: np.ndarray, dp: np.ndarray,
                   wrench_error: np.ndarray):
    """One tick of M ddp + D dp + K p = K_f e (6-vectors, angular first; ``transition`` from
    ``impedance_transition``), the offset then capped at ``max_offset``. Returns (p, dp)."""
    Ad, Bd = transition
    p_new = Ad[:, 0, 0] * p + Ad[:, 0, 1] * dp + Bd[:, 0] * wrench_error
    dp_new = Ad[:, 1, 0] * p + Ad[:, 1, 1] * dp + Bd[:, 1] * wrench_error
    return clamp(p_new, -cfg.max_offset, cfg.max_offset), dp_new


class HandImpedanceControl(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("offsets",)
    LOGGED_FULL = ()

    def __init__(self, cfg: HandImpedanceConfig, dt: float):
        super().__init__()
        cfg.validate("hand_impedance")
        self.cfg, self._dt = cfg, dt
        self._transition = impedance_transition(cfg, dt)
        inputs = {f"{h}_hand_pose": 6 for h in HANDS} | {f"{h}_hand_wrench": 6 for h in HANDS}
        inputs |= {"hand_wrenches": 18, "hands_active": 2}
        outputs = {f"{h}_hand_pose_command": 6 for h in HANDS} | {"offsets": 12}
        self.declare(inputs=inputs, outputs=outputs, state={"offset": 12, "rate": 12, "filtered_wrench": 12},
                     period=dt, views={"inputs": "array", "state": "array", "outputs": "array"})

    def update(self, context, u, x, x_next):
        # an inactive hand (or the block disabled) rests at p = dp = 0
        p, dp, filt = np.zeros((2, 6)), np.zeros((2, 6)), np.zeros((2, 6))
        active = u.hands_active > 0.5 if self.cfg.enabled else np.zeros(2, bool)
        if active.any():
            _, n_meas, f_meas = unpack_hand_wrenches(u.hand_wrenches)
            measured = np.concatenate([n_meas, f_meas], axis=1)  # per hand (moment, force), world
            filt = low_pass_step(x.filtered_wrench.reshape(2, 6), measured, self._dt, self.cfg.wrench_filter_period)
            err = np.zeros((2, 6))
            for i, (pose, planned) in enumerate(((u.left_hand_pose, u.left_hand_wrench),
                                                 (u.right_hand_pose, u.right_hand_wrench))):
                if active[i]:
                    R = rotation_rpy(pose[3:])
                    # R^T (filtered - planned) for the moment and the force: the error in the hand frame
                    err[i] = ((filt[i] - planned).reshape(2, 3) @ R).ravel()
            p, dp = impedance_step(self.cfg, self._transition, x.offset.reshape(2, 6), x.rate.reshape(2, 6), err)
            if not active.all():
                p[~active], dp[~active], filt[~active] = 0.0, 0.0, 0.0
        x_next.offset, x_next.rate, x_next.filtered_wrench = p.ravel(), dp.ravel(), filt.ravel()

    def calc(self, context, u, x, y):
        offsets = x.offset.reshape(2, 6)
        for i, (ref, command) in enumerate(((u.left_hand_pose, y.left_hand_pose_command),
                                            (u.right_hand_pose, y.right_hand_pose_command))):
            p = offsets[i]
            if not p.any():
                command[:] = ref
                continue
            R = rotation_rpy(ref[3:])
            command[:3] = ref[:3] + R @ p[3:]
            command[3:] = rpy_from_rotation(R @ rotation_exp(p[:3]))
        y.offsets = x.offset
