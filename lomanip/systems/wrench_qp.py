"""WrenchDistributionQP: the net foot wrench of the stabilizer (28) distributed over the feet in contact (Fig. 3).

Drake block without discrete state around ``lomanip.wrench_distribution.WrenchDistributor`` (OSQP, set up once);
outputs are computed on demand from the current inputs and cached. The distributor keeps one thing between calls, a
speed-up: the pressure-ratio cost is refreshed (and the closed form refactorised) only when the ratio moves by more
than ``RATIO_STEP`` (0.05), so a solve depends slightly on the ratio it last refreshed at.

Inputs: ``net_wrench`` 6 (moment about the world origin, force), ``left_foot_pose`` / ``right_foot_pose`` 6 (sole frames,
x y z roll pitch yaw), ``contact_phase`` 2 (left, right: 1 if the foot may carry load).
Outputs: ``left_foot_wrench`` / ``right_foot_wrench`` 6 (world axes, moment about the sole centre, force),
``left_foot_wrench_sole`` / ``right_foot_wrench_sole`` 6 (sole frame, at the sole centre), ``left_cop`` /
``right_cop`` 2 (desired CoP in the sole frame), ``saturated`` 1 (1 when the net wrench was infeasible and the closest
feasible wrenches were returned).
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from lomanip.config.controller import WrenchQpConfig
from lomanip.config.models import RobotConfig
from lomanip.layouts import FEET
from lomanip.systems.bundle import declare_bundle, declare_inputs
from lomanip.wrench_distribution import WrenchDistributor
_SIZES = {
    "left_foot_wrench": 6,
    "right_foot_wrench": 6,
    "left_foot_wrench_sole": 6,
    "right_foot_wrench_sole": 6,
    "left_cop": 2,
    "right_cop": 2,
    "saturated": 1,
}


class WrenchDistributionQP(LeafSystem):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("saturated",)
    LOGGED_FULL = ("left_foot_wrench_sole", "right_foot_wrench_sole", "left_cop", "right_cop")

    def __init__(self, qp: WrenchQpConfig | None, robot: RobotConfig, ankle_offsets=None):
        """``robot``: the robot section of a resolved scenario (its CoP region: lomanip.resolve);
        ``ankle_offsets`` (2, 3): the ankles in the sole frames, for ``qp.cost_point: ankle``."""
        super().__init__()
        self.distributor = WrenchDistributor(qp, robot.sole_half_length, robot.sole_half_width,
                                             ankle_offsets=ankle_offsets)
        _, self._inputs = declare_inputs(self, {"net_wrench": 6, "left_foot_pose": 6, "right_foot_pose": 6,
                                                "contact_phase": 2})
        self._offsets, _ = declare_bundle(self, _SIZES, self._calc_bundle, {self.all_input_ports_ticket()})

    def _calc_bundle(self, context, output):
        u = self._inputs.Eval(context)
        sol = self.distributor.solve(u[0:6], u[6:18].reshape(2, 6), (u[18] > 0.5, u[19] > 0.5))
        v = output.get_mutable_value()
        o = self._offsets
        v[o["left_foot_wrench"]] = sol.world[0]
        v[o["right_foot_wrench"]] = sol.world[1]
        v[o["left_foot_wrench_sole"]] = sol.local[0]
        v[o["right_foot_wrench_sole"]] = sol.local[1]
        v[o["left_cop"]] = sol.cop[0]
        v[o["right_cop"]] = sol.cop[1]
        v[o["saturated"]] = float(sol.saturated)
