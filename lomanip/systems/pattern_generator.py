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

from lomanip.dynamics import ext_zmp
from lomanip.preview import PreviewGains
from lomanip.systems.block import Block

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


class PreviewControlPG(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("com", "dcm", "zmp", "ext_zmp", "kappa")
    LOGGED_FULL = ("com_vel", "com_acc", "gamma")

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
        self._K_ff = gains.K_ff
        self._A_rows = tuple(tuple(float(a) for a in row) for row in gains.A)
        self._B_rows = tuple(float(b) for b in gains.B[:, 0])
        self._K_fb_rows = tuple(float(k) for k in gains.K_fb)
        self._C_row = tuple(float(c) for c in gains.C[0])
        self._omega = gains.omega
        c0 = np.asarray(initial_com_xy, dtype=float)[:2]
        self.declare(
            inputs={"zmp_ref_horizon": 2 * (n_h + 1), "kappa_horizon": n_h + 1, "gamma_horizon": 2 * (n_h + 1)},
            # per axis: the CoM's position, velocity and acceleration (10a), at rest at the start
            state={"x": [c0[0], 0.0, 0.0], "y": [c0[1], 0.0, 0.0]},
            outputs={"com": 3, "com_vel": 3, "com_acc": 3, "dcm": 2, "ext_zmp": 2, "zmp": 2, "kappa": 1, "gamma": 2},
            period=gains.dt, views={"inputs": "array"})

    def _planned(self, u, rows: slice):
        """(z_ref, kappa, gamma) of the horizon's ``rows`` (views of the inputs), under the ablations."""
        kappa, gamma = planned_scale_offset(u.kappa_horizon[rows], u.gamma_horizon.reshape(-1, 2)[rows],
                                            self.kappa_mode, self.hand_wrenches)
        return u.zmp_ref_horizon.reshape(-1, 2)[rows], kappa, gamma

    def update(self, context, u, x, x_next):
        zmp, kappa, gamma = self._planned(u, slice(1, None))
        ref = ext_zmp(zmp, kappa, gamma)  # z_hat_ref[k+1..k+N_h], eq. (9)
        ff = (self._K_ff @ ref).tolist()
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = self._A_rows
        B0, B1, B2 = self._B_rows
        k0, k1, k2 = self._K_fb_rows
        for axis, (p, v, a) in enumerate((x.x, x.y)):
            jerk = ff[axis] - (k0 * p + k1 * v + k2 * a)  # eq. (12)
            new = (a0 * p + a1 * v + a2 * a + B0 * jerk, b0 * p + b1 * v + b2 * a + B1 * jerk,
                   c0 * p + c1 * v + c2 * a + B2 * jerk)  # eq. (10a)
            if axis == 0:
                x_next.x = new
            else:
                x_next.y = new

    def calc(self, context, u, x, y):
        cx, dcx, ddcx = x.x
        cy, dcy, ddcy = x.y
        _, kappa, gamma = self._planned(u, slice(0, 1))
        kappa, (gx, gy) = float(kappa[0]), gamma[0].tolist()
        C0, C1, C2 = self._C_row
        ex, ey = C0 * cx + C1 * dcx + C2 * ddcx, C0 * cy + C1 * dcy + C2 * ddcy  # eq. (10b)
        w = self._omega
        y.com = (cx, cy, self.com_height)
        y.com_vel = (dcx, dcy, 0.0)
        y.com_acc = (ddcx, ddcy, 0.0)
        y.dcm = (cx + dcx / w, cy + dcy / w)  # eq. (6)
        y.ext_zmp = (ex, ey)
        y.zmp = ((ex + gx) / kappa, (ey + gy) / kappa)  # z = (z_hat + gamma) / kappa, eq. (9)
        y.kappa = kappa
        y.gamma = (gx, gy)
