"""ReferenceGenerator: the plan of Fig. 1's top block as Drake output ports.

Memoryless: every output is a function of time only, read from a ``ReferencePlan`` sampled once on the controller
grid (index k = floor(t / dt)), so evaluating it costs a slice copy. Horizons hold samples k..k+N_h (N_h + 1 rows,
row 0 is "now"); 2-D horizons are flattened row-major (x0, y0, x1, y1, ...).

Output ports (world frame, SI):
- ``zmp_ref_horizon`` 2(N_h+1), ``kappa_horizon`` N_h+1, ``gamma_horizon`` 2(N_h+1): the PG's inputs; it builds
  the ext-ZMP horizon kappa z_ref - gamma (eq. 9) from them, applying its ablation switches;
- ``zmp_ref`` 2, ``ext_zmp_ref`` 2, ``kappa`` 1, ``gamma`` 2: the same at tick k (planned, from the reference wrenches);
- ``{left,right}_foot_pose`` 6 (sole frame x, y, z, roll, pitch, yaw), ``{left,right}_foot_velocity`` 6
  (v, omega), ``contact_phase`` 2 (left, right in contact: 1.0 or 0.0), ``swing_remaining`` 2 (time left in each
  foot's swing, 0 in contact);
- ``{left,right}_hand_pose`` 6, ``{left,right}_hand_wrench`` 6: the planned wrench acting on the robot in world,
  Drake's spatial-force order (moment, force), zero when the hand is not in contact;
- ``object_pose`` 6 (x, y, z, roll, pitch, yaw): the manipulated object's planned pose, when there is one.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from lomanip.layouts import FEET, HANDS
from lomanip.plan import ReferencePlan
from lomanip.systems.bundle import declare_bundle


class ReferenceGenerator(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("zmp_ref", "ext_zmp_ref", "kappa", "gamma", "contact_phase", "left_foot_pose", "right_foot_pose",
              "left_hand_wrench", "right_hand_wrench", "left_hand_pose", "right_hand_pose")
    LOGGED_FULL = ()

    def __init__(self, plan: ReferencePlan):
        super().__init__()
        self.plan = plan
        n_h = plan.horizon_steps
        self._n_h = n_h
        self._zmp_flat = np.ascontiguousarray(plan.zmp).ravel()
        self._gamma_flat = np.ascontiguousarray(plan.gamma).ravel()
        hand_wrench = {}
        for h in HANDS:
            w = np.concatenate([plan.hands[h]["moment"], plan.hands[h]["force"]], axis=1)
            hand_wrench[h] = w * plan.hands[h]["contact"][:, None]
        time_only = {self.time_ticket()}

        # the three horizons are slices of one bundle (one callback per tick, see lomanip.systems.bundle)
        self._horizons = ((self._zmp_flat, 2), (plan.kappa, 1), (self._gamma_flat, 2))
        declare_bundle(
            self, {"zmp_ref_horizon": 2 * (n_h + 1), "kappa_horizon": n_h + 1, "gamma_horizon": 2 * (n_h + 1)},
            self._calc_horizons, time_only, bundle="horizons",
        )
        now = {"zmp_ref": plan.zmp, "ext_zmp_ref": plan.ext_zmp, "kappa": plan.kappa, "gamma": plan.gamma}
        for f in FEET:
            now[f"{f}_foot_pose"] = plan.feet[f]["pose"]
            now[f"{f}_foot_velocity"] = plan.feet[f]["velocity"]
        now["contact_phase"] = np.stack([plan.feet[f]["contact"] for f in FEET], axis=1).astype(float)
        now["swing_remaining"] = np.stack([plan.feet[f]["swing_remaining"] for f in FEET], axis=1)
        for h in HANDS:
            now[f"{h}_hand_pose"] = plan.hands[h]["pose"]
            now[f"{h}_hand_wrench"] = hand_wrench[h]
        if plan.object_pose is not None:
            now["object_pose"] = plan.object_pose
            self.LOGGED = self.LOGGED + ("object_pose",)
        # every "now" signal is a slice of one row of this table (one bundle, see lomanip.systems.bundle)
        columns = [a.reshape(len(a), -1) for a in now.values()]
        self._now = np.ascontiguousarray(np.concatenate(columns, axis=1))
        declare_bundle(self, {name: c.shape[1] for name, c in zip(now, columns)}, self._calc_now, time_only)

    def _calc_horizons(self, context, output) -> None:
        k = self.plan.index(context.get_time())
        v = output.get_mutable_value()
        i = 0
        for flat, width in self._horizons:
            n = width * (self._n_h + 1)
            v[i : i + n] = flat[width * k : width * k + n]
            i += n

    def _calc_now(self, context, output) -> None:
        output.get_mutable_value()[:] = self._now[self.plan.index(context.get_time())]
