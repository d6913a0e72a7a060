"""PreviewControlPG: the loco-manipulation pattern generator of section IV as a discrete Drake system.

Kajita's preview control (10)-(12) run unchanged on the ext-ZMP z_hat = kappa z - gamma (9). Each tick (period dt) it
reads the reference horizon (k..k+N_h) from the ReferenceGenerator, builds z_hat_ref[k+1..k+N_h] from kappa(t) z_ref(t)
- gamma(t) using the future planned hand wrenches, and advances its own state x_c = [c, dc, ddc] per axis by (12).
Open loop: the state is the PG's own previous output, never the measured CoM.

Ablations (``kappa_mode``, ``hand_wrenches``):
- 'model' / 'use': the paper's PG;
- kappa_mode 'one': the ZMP scale is ignored (kappa forced to 1 in (9)), gamma kept: the conventional "ZMP offset" PG;
- hand_wrenches 'ignore': plans as if there were no hand wrenches (kappa = 1, gamma = 0).
The PG's ``kappa``/``gamma`` outputs are the values it planned with, i.e. the ST's kappa^d, gamma^d.

Outputs: ``com`` c^d (3, z = CoM height), ``com_vel`` (3), ``com_acc`` (3), ``dcm`` xi^d (2, eq. 6), ``ext_zmp`` (2,
eq. 10b), ``zmp`` z^d = (z_hat + gamma) / kappa (2), ``kappa`` (1), ``gamma`` (2).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from lomanip.dynamics import ext_zmp, zmp_from_ext_zmp
from lomanip.preview import PreviewGains
from lomanip.systems.bundle import declare_bundle

KAPPA_MODES = ("model", "one")
HAND_WRENCH_MODES = ("use", "ignore")


def planned_scale_offset(kappa: np.ndarray, gamma: np.ndarray, kappa_mode: str, hand_wrenches: str):
    """The (kappa, gamma) the PG plans with under its ablation switches (arrays of any leading shape)."""
    if hand_wrenches == "ignore":
        return np.ones_like(kappa), np.zeros_like(gamma)
    if kappa_mode == "one":
        return np.ones_like(kappa), gamma
    return kappa, gamma


def initial_com(kappa: float, gamma: np.ndarray, zmp: np.ndarray, kappa_mode: str, hand_wrenches: str) -> np.ndarray:
    """The PG's CoM (xy) at rest at t = 0: on the ext-ZMP kappa z - gamma (9) it plans for, under its switches."""
    k, g = planned_scale_offset(np.array([kappa]), np.asarray(gamma, float)[None, :], kappa_mode, hand_wrenches)
    return k[0] * np.asarray(zmp, float) - g[0]


class PreviewControlPG(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("com", "dcm", "zmp", "ext_zmp", "kappa")
    LOGGED_FULL = ("com_vel", "com_acc", "gamma")

    SIZES = {"com": 3, "com_vel": 3, "com_acc": 3, "dcm": 2, "ext_zmp": 2, "zmp": 2, "kappa": 1, "gamma": 2}

    def __init__(
        self,
        gains: PreviewGains,
        com_height: float,
        initial_com_xy,
        kappa_mode: str = "model",
        hand_wrenches: str = "use",
    ):
        super().__init__()
        if kappa_mode not in KAPPA_MODES:
            raise ValueError(f"PreviewControlPG: kappa_mode must be one of {KAPPA_MODES}, got {kappa_mode!r}")
        if hand_wrenches not in HAND_WRENCH_MODES:
            raise ValueError(
                f"PreviewControlPG: hand_wrenches must be one of {HAND_WRENCH_MODES}, got {hand_wrenches!r}"
            )
        self.gains = gains
        self.kappa_mode = kappa_mode
        self.hand_wrenches = hand_wrenches
        self.com_height = float(com_height)
        n_h = gains.horizon_steps
        self._n_h = n_h
        self._A = gains.A
        self._B = gains.B[:, 0]
        self._K_fb = gains.K_fb
        self._K_ff = gains.K_ff
        self._C = gains.C[0]
        self._omega = gains.omega

        self._zmp_in = self.DeclareVectorInputPort("zmp_ref_horizon", 2 * (n_h + 1))
        self._kappa_in = self.DeclareVectorInputPort("kappa_horizon", n_h + 1)
        self._gamma_in = self.DeclareVectorInputPort("gamma_horizon", 2 * (n_h + 1))
        x0 = np.zeros(6)
        x0[0], x0[3] = np.asarray(initial_com_xy, dtype=float)[:2]
        self._xd = self.DeclareDiscreteState(BasicVector(x0))
        self.DeclarePeriodicDiscreteUpdateEvent(gains.dt, 0.0, self._update)

        self._layout, _ = declare_bundle(
            self, self.SIZES, self._calc_bundle, {self.discrete_state_ticket(self._xd), self.all_input_ports_ticket()}
        )

    # --------------------------------------------------------------------------------------------- helpers
    def _x(self, context) -> np.ndarray:
        """State as (3, 2): rows c, dc, ddc; columns x, y."""
        return context.get_discrete_state(self._xd).get_value().reshape(2, 3).T

    def _planned(self, context, rows: slice):
        kappa = self._kappa_in.Eval(context)[rows]
        gamma = self._gamma_in.Eval(context).reshape(-1, 2)[rows]
        return planned_scale_offset(kappa, gamma, self.kappa_mode, self.hand_wrenches)

    def _update(self, context, discrete_state):
        x = self._x(context)
        zmp = self._zmp_in.Eval(context).reshape(-1, 2)[1:]
        kappa, gamma = self._planned(context, slice(1, None))
        ref = ext_zmp(zmp, kappa, gamma)  # z_hat_ref[k+1..k+N_h], eq. (9)
        u = self._K_ff @ ref - self._K_fb @ x  # eq. (12)
        x_next = self._A @ x + np.outer(self._B, u)  # eq. (10a)
        discrete_state.get_mutable_vector(self._xd).get_mutable_value()[:] = x_next.T.ravel()

    # --------------------------------------------------------------------------------------------- outputs
    def _calc_bundle(self, context, output):
        x = self._x(context)
        lay = self._layout
        v = output.get_mutable_value()
        kappa, gamma = self._planned(context, slice(0, 1))
        ext = self._C @ x  # eq. (10b)
        v[lay["com"]] = (x[0, 0], x[0, 1], self.com_height)
        v[lay["com_vel"]] = (x[1, 0], x[1, 1], 0.0)
        v[lay["com_acc"]] = (x[2, 0], x[2, 1], 0.0)
        v[lay["dcm"]] = x[0] + x[1] / self._omega  # eq. (6)
        v[lay["ext_zmp"]] = ext
        v[lay["zmp"]] = zmp_from_ext_zmp(ext, kappa[0], gamma[0])
        v[lay["kappa"]] = kappa
        v[lay["gamma"]] = gamma[0]
