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

from lomanip.layouts import FEET, HANDS
from lomanip.plan import ReferencePlan
from lomanip.systems.block import Block


class ReferenceGenerator(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("zmp_ref", "ext_zmp_ref", "kappa", "gamma", "contact_phase", "left_foot_pose", "right_foot_pose",
              "left_hand_wrench", "right_hand_wrench", "left_hand_pose", "right_hand_pose")
    LOGGED_FULL = ()

    def __init__(self, plan: ReferencePlan):
        super().__init__()
        self.plan = plan
        n_h = plan.horizon_steps
        # the horizons: flat (x0, y0, x1, y1, ...) tables, a tick's horizon is the slice from its row on
        self._horizons = {"zmp_ref_horizon": (np.ascontiguousarray(plan.zmp).ravel(), 2),
                          "kappa_horizon": (plan.kappa, 1),
                          "gamma_horizon": (np.ascontiguousarray(plan.gamma).ravel(), 2)}
        now = {"zmp_ref": plan.zmp, "ext_zmp_ref": plan.ext_zmp, "kappa": plan.kappa, "gamma": plan.gamma}
        for f in FEET:
            now[f"{f}_foot_pose"] = plan.feet[f]["pose"]
            now[f"{f}_foot_velocity"] = plan.feet[f]["velocity"]
        now["contact_phase"] = np.stack([plan.feet[f]["contact"] for f in FEET], axis=1).astype(float)
        now["swing_remaining"] = np.stack([plan.feet[f]["swing_remaining"] for f in FEET], axis=1)
        for h in HANDS:
            now[f"{h}_hand_pose"] = plan.hands[h]["pose"]
            # the planned wrench acting on the robot (moment, force), zero when the hand is not in contact
            wrench = np.concatenate([plan.hands[h]["moment"], plan.hands[h]["force"]], axis=1)
            now[f"{h}_hand_wrench"] = wrench * plan.hands[h]["contact"][:, None]
        if plan.object_pose is not None:
            now["object_pose"] = plan.object_pose
            self.LOGGED = self.LOGGED + ("object_pose",)
        # every "now" signal is a slice of one row of this table, laid out as the main outputs (one row copy writes
        # them all); the horizons are a group of their own (a face's Demultiplexer copies its bundle per signal)
        columns = {name: a.reshape(len(a), -1) for name, a in now.items()}
        self._now = np.ascontiguousarray(np.concatenate(list(columns.values()), axis=1))
        horizons = {name: width * (n_h + 1) for name, (_, width) in self._horizons.items()}
        self.declare(outputs={name: c.shape[1] for name, c in columns.items()}, groups={"horizons": horizons},
                     depends=("time",), views={"outputs": "array"})

    def calc_horizons(self, context, u, x, y):
        k = self.plan.index(context.get_time())
        for name, (table, width) in self._horizons.items():
            n = self.output_sizes[name]
            setattr(y, name, table[width * k : width * k + n])

    def calc(self, context, u, x, y):
        y.array[:] = self._now[self.plan.index(context.get_time())]
