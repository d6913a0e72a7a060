"""WrenchDistributionQP: the net foot wrench of the stabilizer (28) distributed over the feet in contact (Fig. 3).

Drake block without discrete state around ``lomanip.wrench_distribution.WrenchDistributor`` (OSQP, set up once);
outputs are computed on demand from the current inputs and cached. The distributor keeps one thing between calls, a
speed-up: the pressure-ratio cost is refreshed (and the closed form refactorised) only when the ratio moves by more
than ``RATIO_STEP`` (0.05), so a solve depends slightly on the ratio it last refreshed at.

Parameters: the QP's section, the soles' CoP region (half length and width about the sole frames: the resolved
scenario's ``robot.sole_half_length`` / ``sole_half_width``), the ankles in the sole frames (``qp.cost_point: ankle``).

Inputs: ``net_wrench`` 6 (moment about the world origin, force), ``left_foot_pose`` / ``right_foot_pose`` 6 (sole frames,
x y z roll pitch yaw), ``contact_phase`` 2 (left, right: 1 if the foot may carry load).
Outputs: ``left_foot_wrench`` / ``right_foot_wrench`` 6 (world axes, moment about the sole centre, force),
``left_foot_wrench_sole`` / ``right_foot_wrench_sole`` 6 (sole frame, at the sole centre), ``left_cop`` /
``right_cop`` 2 (desired CoP in the sole frame), ``saturated`` 1 (1 when the net wrench was infeasible and the closest
feasible wrenches were returned).
"""

from __future__ import annotations

from lomanip.config.controller import WrenchQpConfig
from lomanip.layouts import FEET
from lomanip.systems.block import Block
from lomanip.wrench_distribution import WrenchDistributor


class WrenchDistributionQP(Block):
    # the signals every run logs, and what ``sim.log: full`` adds (lomanip.diagram.blocks)
    LOGGED = ("saturated",)
    LOGGED_FULL = ("left_foot_wrench_sole", "right_foot_wrench_sole", "left_cop", "right_cop")

    def __init__(self, qp: WrenchQpConfig | None, sole_half_length: float, sole_half_width: float,
                 ankle_offsets=None):
        super().__init__()
        self.distributor = WrenchDistributor(qp, sole_half_length, sole_half_width, ankle_offsets=ankle_offsets)
        outputs = {f"{f}_foot_wrench": 6 for f in FEET} | {f"{f}_foot_wrench_sole": 6 for f in FEET}
        outputs |= {f"{f}_cop": 2 for f in FEET} | {"saturated": 1}
        self.declare(inputs={"net_wrench": 6, "left_foot_pose": 6, "right_foot_pose": 6, "contact_phase": 2},
                     outputs=outputs, depends=("inputs",), views={"inputs": "array", "outputs": "array"})
        # both feet's signals in one array operation each
        out = self.output_layouts["outputs"]
        self._poses = self.span(self.input_layout, "left_foot_pose", "right_foot_pose")
        self._world = self.span(out, "left_foot_wrench", "right_foot_wrench")
        self._local = self.span(out, "left_foot_wrench_sole", "right_foot_wrench_sole")
        self._cops = self.span(out, "left_cop", "right_cop")

    def calc(self, context, u, x, y):
        contact, inputs, out = u.contact_phase, u.array, y.array
        sol = self.distributor.solve(u.net_wrench, inputs[self._poses].reshape(2, 6),
                                     (contact[0] > 0.5, contact[1] > 0.5))
        out[self._world] = sol.world.ravel()
        out[self._local] = sol.local.ravel()
        out[self._cops] = sol.cop.ravel()
        y.saturated = float(sol.saturated)
