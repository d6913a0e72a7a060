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
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from pydrake.systems.framework import LeafSystem

from lomanip.config.controller import HandImpedanceConfig
from lomanip.dcm_control import low_pass_step
from lomanip.layouts import HANDS, unpack_hand_wrenches
from lomanip.spatial import clamp, rotation_exp, rotation_rpy, rpy_from_rotation
from lomanip.systems.bundle import declare_bundle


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


class HandImpedanceControl(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("offsets",)
    LOGGED_FULL = ()

    def __init__(self, cfg: HandImpedanceConfig, dt: float):
        super().__init__()
        cfg.validate("hand_impedance")
        self.cfg, self._dt = cfg, dt
        self._pose = [self.DeclareVectorInputPort(f"{h}_hand_pose", 6) for h in HANDS]
        self._ref = [self.DeclareVectorInputPort(f"{h}_hand_wrench", 6) for h in HANDS]
        self._meas = self.DeclareVectorInputPort("hand_wrenches", 18)
        self._active = self.DeclareVectorInputPort("hands_active", 2)
        self._x = self.DeclareDiscreteState(36)  # per hand: p (6), dp (6), filtered measured wrench (6)
        self.DeclarePeriodicDiscreteUpdateEvent(dt, 0.0, self._update)
        self._transition = impedance_transition(cfg, dt)
        prereq = {self.discrete_state_ticket(self._x), self._pose[0].ticket(), self._pose[1].ticket()}
        sizes = {f"{h}_hand_pose_command": 6 for h in HANDS} | {"offsets": 12}
        self._layout, _ = declare_bundle(self, sizes, self._calc_bundle, prereq)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._x).get_value().reshape(2, 3, 6)
        new = np.zeros((2, 3, 6))  # an inactive hand (or the block disabled) rests at p = dp = 0
        active = self._active.Eval(context) > 0.5 if self.cfg.enabled else np.zeros(2, bool)
        if active.any():
            _, n_meas, f_meas = unpack_hand_wrenches(self._meas.Eval(context))
            measured = np.concatenate([n_meas, f_meas], axis=1)  # per hand (moment, force), world
            filt = low_pass_step(x[:, 2], measured, self._dt, self.cfg.wrench_filter_period)
            err = np.zeros((2, 6))
            for i in (0, 1):
                if active[i]:
                    R = rotation_rpy(self._pose[i].Eval(context)[3:])
                    # R^T (filtered - planned) for the moment and the force: the error in the hand frame
                    err[i] = ((filt[i] - self._ref[i].Eval(context)).reshape(2, 3) @ R).ravel()
            new[:, 0], new[:, 1] = impedance_step(self.cfg, self._transition, x[:, 0], x[:, 1], err)
            new[:, 2] = filt
            if not active.all():
                new[~active] = 0.0
        discrete_state.get_mutable_vector(self._x).get_mutable_value()[:] = new.ravel()

    def _calc_bundle(self, context, output):
        x = context.get_discrete_state(self._x).get_value().reshape(2, 3, 6)
        out = output.get_mutable_value()
        for i, h in enumerate(HANDS):
            p = x[i, 0]
            ref = self._pose[i].Eval(context)
            v = out[self._layout[f"{h}_hand_pose_command"]]  # a view into the bundle
            if not p.any():
                v[:] = ref
                continue
            R = rotation_rpy(ref[3:])
            v[:3] = ref[:3] + R @ p[3:]
            v[3:] = rpy_from_rotation(R @ rotation_exp(p[:3]))
        out[self._layout["offsets"]] = x[:, 0].ravel()
