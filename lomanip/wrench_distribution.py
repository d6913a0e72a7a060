"""Distribution of the net foot wrench over the feet (Caron et al. 2019, as mc_rtc's stabilizer), solved with OSQP.

Variables: each foot's wrench at its sole centre in its sole frame, x = [tau_L, f_L, tau_R, f_R] (12). Constraints per
foot: the contact wrench cone of a rectangular sole (Caron et al. 2015: friction pyramid, CoP inside the sole, yaw
torque bounds; 16 rows); f_z >= ``min_normal_force`` on each foot in double support; a swinging foot's wrench is 0.

Two QPs are set up once and ``update``d every tick (warm-started):
- the *exact* QP: sum of the foot wrenches = the net wrench (equality), cost = ankle torques + pressure ratio;
- the *saturating* QP, used only when the exact one is infeasible (ZMP outside the support polygon, friction): the
  net force is kept as an equality (after saturating it into the friction cone and above the minimum normal forces)
  and the net moment error becomes a cost, so the CoP lands on the point of the support polygon nearest the
  requested ZMP. The solution is then flagged ``saturated``.

Pressure ratio: r = fraction of the way from the left to the right sole centre (``cost_point: ankle``: ankle) of the
net wrench's ZMP, cost ((1 - r) f_Rz - r f_Lz)^2 (zero when the feet share the load in proportion to their distance to
the ZMP).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import osqp

from lomanip.config.controller import WrenchQpConfig
from lomanip.dynamics import wrench_zmp
from lomanip.qp import INF, CscPattern
from lomanip.spatial import cross3, rotation_rpy, skew

OSQP_EPS = 1e-5
OSQP_MAX_ITER = 1000
RATIO_STEP = 0.05  # the pressure-ratio cost is refreshed (OSQP refactorises) when r moves by this much


def contact_wrench_cone(half_length: float, half_width: float, friction: float) -> np.ndarray:
    """16 x 6 matrix C with C w <= 0 iff the wrench w = [tau, f] (at the sole centre, sole frame) can be produced by
    contact forces inside the friction pyramid at the corners of the rectangle [-X, X] x [-Y, Y] (Caron et al. 2015)."""
    X, Y, mu = half_length, half_width, friction
    rows = []
    for s in (1.0, -1.0):
        rows += [[0, 0, 0, s, 0, -mu], [0, 0, 0, 0, s, -mu]]  # friction pyramid
        rows += [[s, 0, 0, 0, 0, -Y], [0, s, 0, 0, 0, -X]]  # CoP inside the sole
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):  # tau_z_min <= tau_z <= tau_z_max
            rows.append([s1 * mu, s2 * mu, 1, s1 * Y, s2 * X, -mu * (X + Y)])
            rows.append([-s1 * mu, -s2 * mu, -1, s1 * Y, s2 * X, -mu * (X + Y)])
    return np.array(rows, dtype=float)


# mc_rtc's ankle-torque row weights for (tau_x, tau_y, tau_z, f_x, f_y, f_z)
ANKLE_ROW_WEIGHTS = np.array([1.0, 1.0, 1e-4, 1e-3, 1e-3, 1e-4])


@dataclass
class WrenchSolution:
    local: np.ndarray  # (2, 6) [tau, f] at each sole centre in its sole frame (left, right)
    world: np.ndarray  # (2, 6) [tau about the sole centre, f] in world axes
    cop: np.ndarray  # (2, 2) CoP in each sole frame (0 when unloaded)
    saturated: bool
    status: str


class WrenchDistributor:
    """Set up once; ``solve`` every tick.

    Each tick the exact QP's equality-constrained minimiser is first computed in closed form (x = Z w, Z from the KKT
    system of the current foot geometry, refreshed only when the geometry or the pressure ratio changes). When it
    satisfies every inequality it *is* the QP's optimum and OSQP is not needed; otherwise the OSQP problem (set up
    once, ``update``d with the tick's data, warm-started from that point) solves the exact QP, and if that is
    infeasible the saturating QP does.
    """

    def __init__(
        self,
        params: WrenchQpConfig | None = None,
        sole_half_length: float = 0.10,
        sole_half_width: float = 0.04,
        always_osqp: bool = False,
        ankle_offsets=None,
    ):
        self.params = p = params if params is not None else WrenchQpConfig()
        p.validate("qp")
        if not (sole_half_length > 0.0 and sole_half_width > 0.0):
            raise ValueError(f"sole half sizes must be > 0, got {sole_half_length}, {sole_half_width}")
        self.always_osqp = always_osqp
        self._C = contact_wrench_cone(sole_half_length, sole_half_width, p.friction)
        nc = self._nc = self._C.shape[0]
        # ``ankle_offsets`` (2, 3): each ankle's position in its sole frame (z is dropped: its projection on the sole).
        # With ``cost_point: ankle`` the ankle-torque cost weighs the torque about it, tau_a = tau - d x f, and the
        # pressure ratio is taken between the ankles (mc_rtc); otherwise both use the sole centres (d = 0).
        d = np.zeros((2, 3))
        if p.cost_point == "ankle":
            if ankle_offsets is None:
                raise ValueError("qp.cost_point 'ankle' needs the ankles' offsets in the sole frames (ankle_offsets)")
            d[:, :2] = np.asarray(ankle_offsets, dtype=float).reshape(2, 3)[:, :2]
        self._ankle_offsets = d
        self._P_ankle = np.zeros((12, 12))
        for i in range(2):
            T = np.eye(6)
            T[:3, 3:] = -skew(d[i])  # sole-frame wrench [tau about the sole centre, f] -> [tau about the ankle, f]
            self._P_ankle[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = T.T @ np.diag(p.weight_ankle * ANKLE_ROW_WEIGHTS) @ T
        self._reg = 1e-9 * np.eye(12)
        cones = np.zeros((2 * nc, 12))
        cones[:nc, :6] = self._C
        cones[nc:, 6:] = self._C
        self._cones = cones
        self._m_exact = 6 + 2 * nc + 12
        self._m_sat = 3 + 2 * nc + 12
        pmask = np.triu(np.eye(12, dtype=bool))
        pmask[5, 11] = True  # the pressure ratio couples f_Lz and f_Rz
        pmask |= np.triu(self._P_ankle != 0.0)  # the ankle point couples a foot's torques and forces
        self._p_exact = CscPattern(pmask)
        self._p_sat = CscPattern(np.triu(np.ones((12, 12), dtype=bool)))
        amask = np.zeros((self._m_exact, 12), dtype=bool)
        amask[:6] = True
        amask[6 : 6 + 2 * nc] = cones != 0.0
        amask[6 + 2 * nc :] = np.eye(12, dtype=bool)
        self._a_exact = CscPattern(amask)
        settings = dict(
            verbose=False,
            eps_abs=OSQP_EPS,
            eps_rel=OSQP_EPS,
            eps_prim_inf=1e-5,
            polishing=True,
            polish_refine_iter=3,
            warm_starting=True,
            max_iter=OSQP_MAX_ITER,
            check_termination=5,
        )
        self._R = [np.eye(3), np.eye(3)]
        self._ref = np.zeros(3)
        self._G = self._net_map(np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]), self._R, self._ref)
        self._exact = osqp.OSQP()
        self._exact.setup(
            P=self._p_exact.matrix(np.triu(self._P_ankle + self._reg)),
            q=np.zeros(12),
            A=self._a_exact.matrix(np.vstack([self._G, cones, np.eye(12)])),
            l=np.full(self._m_exact, -INF),
            u=np.full(self._m_exact, INF),
            **settings,
        )
        smask = np.zeros((self._m_sat, 12), dtype=bool)
        smask[:3] = True
        smask[3:] = amask[6:]
        self._a_sat = CscPattern(smask)
        self._sat = osqp.OSQP()
        self._sat.setup(
            P=self._p_sat.matrix(np.triu(self._sat_hessian(self._G))),
            q=np.zeros(12),
            A=self._a_sat.matrix(np.vstack([self._G[3:], cones, np.eye(12)])),
            l=np.full(self._m_sat, -INF),
            u=np.full(self._m_sat, INF),
            **settings,
        )
        # per-tick buffers
        self._l_exact = np.full(self._m_exact, -INF)
        self._u_exact = np.full(self._m_exact, INF)
        self._u_exact[6 : 6 + 2 * nc] = 0.0
        self._l_sat = np.full(self._m_sat, -INF)
        self._u_sat = np.full(self._m_sat, INF)
        self._u_sat[3 : 3 + 2 * nc] = 0.0
        self._w = np.zeros(6)
        self._geometry = None
        self._ratio = None
        self._Z = None
        self._osqp_dirty_A = self._osqp_dirty_P = self._sat_dirty = True
        self.osqp_calls = 0

    # ------------------------------------------------------------------ matrices
    @staticmethod
    def _net_map(positions: np.ndarray, rotations, ref: np.ndarray) -> np.ndarray:
        """G (6 x 12): local sole wrenches -> net wrench [moment about ref, force] in world."""
        G = np.zeros((6, 12))
        for i in range(2):
            R = rotations[i]
            G[:3, 6 * i : 6 * i + 3] = R
            G[:3, 6 * i + 3 : 6 * i + 6] = skew(positions[i] - ref) @ R
            G[3:, 6 * i + 3 : 6 * i + 6] = R
        return G

    def _sat_hessian(self, G: np.ndarray) -> np.ndarray:
        return self.params.weight_net_moment * G[:3].T @ G[:3] + self._P_ankle + self._reg

    def _exact_hessian(self, ratio: float) -> np.ndarray:
        a = np.zeros(12)
        a[5], a[11] = -ratio, 1.0 - ratio
        return self._P_ankle + self._reg + self.params.weight_pressure * np.outer(a, a)

    def _set_geometry(self, poses: np.ndarray, contact: tuple[bool, bool]) -> None:
        positions = poses[:, :3]
        if all(contact):
            self._ref = 0.5 * (positions[0] + positions[1])
        else:
            self._ref = positions[0].copy() if contact[0] else positions[1].copy()
        self._R = [rotation_rpy(poses[i, 3:]) for i in range(2)]
        self._G = self._net_map(positions, self._R, self._ref)
        rot = np.zeros((12, 12))
        for i in range(2):
            rot[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] = self._R[i]
            rot[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] = self._R[i]
        self._rot = rot
        self._free = np.array([j for i in range(2) if contact[i] for j in range(6 * i, 6 * i + 6)])
        self._ratio_points = np.array([(positions[i] + self._R[i] @ self._ankle_offsets[i])[:2] for i in range(2)])
        self._geometry = (self._support_key(poses, contact), contact)
        self._pose_key = poses.tobytes()
        self._ratio = None
        self._osqp_dirty_A = self._sat_dirty = True

    def _set_ratio(self, ratio: float) -> None:
        """Closed-form minimiser of the exact QP without inequalities: x = Z w (KKT of P and the net-wrench map)."""
        self._ratio = ratio
        P = self._exact_hessian(ratio)
        F = self._free
        E = self._G[:, F]
        n = F.size
        if n == 6:  # single support: the support foot's wrench is determined by the net wrench
            ZF = np.linalg.inv(E)
        else:
            kkt = np.zeros((n + 6, n + 6))
            kkt[:n, :n] = P[np.ix_(F, F)]
            kkt[:n, n:] = E.T
            kkt[n:, :n] = E
            ZF = np.linalg.inv(kkt)[:n, n:]
        Z = np.zeros((12, 6))
        Z[F] = ZF
        self._Z = Z
        self._P_exact_now = P
        self._osqp_dirty_P = True

    # ------------------------------------------------------------------ solve
    def solve(self, net_wrench: np.ndarray, sole_poses: np.ndarray, contact) -> WrenchSolution:
        """``net_wrench`` [moment about the world origin, force] (6); ``sole_poses`` (2, 6) x, y, z, roll, pitch, yaw
        of the left and right sole frames; ``contact`` (2,) truthy if the foot may carry load."""
        poses = np.asarray(sole_poses, dtype=float)
        contact = (bool(contact[0]), bool(contact[1]))
        if not (contact[0] or contact[1]):
            raise ValueError("WrenchDistributor.solve: no foot in contact")
        if (self._geometry is None or self._geometry[1] != contact
                or self._geometry[0] != self._support_key(poses, contact)):
            self._set_geometry(poses, contact)
        n_o, f = net_wrench[:3], net_wrench[3:]
        w = self._w
        w[:3] = n_o - cross3(self._ref, f)  # moment about the reference point
        w[3:] = f
        ratio = self._pressure_ratio(n_o, f, contact)
        if self._ratio is None or abs(ratio - self._ratio) > RATIO_STEP:
            self._set_ratio(ratio)
        x = self._Z @ w
        if self.always_osqp or not self._feasible(x, contact):
            if self._pose_key != poses.tobytes():  # OSQP's matrices also hold the swinging foot's (zero) columns
                self._set_geometry(poses, contact)
                self._set_ratio(ratio)
                x = self._Z @ w
            x, status, saturated = self._solve_osqp(w, x, contact)
        else:
            status, saturated = "closed form", False
        local = x.reshape(2, 6)
        world = (self._rot @ x).reshape(2, 6)
        cop = np.zeros((2, 2))
        for i in range(2):
            fz = x[6 * i + 5]
            if fz > 1e-6:
                cop[i, 0], cop[i, 1] = -x[6 * i + 1] / fz, x[6 * i] / fz
        return WrenchSolution(local=local, world=world, cop=cop, saturated=saturated, status=status)

    def _feasible(self, x: np.ndarray, contact) -> bool:
        if contact[0] and contact[1]:
            fmin = self.params.min_normal_force
            if x[5] < fmin or x[11] < fmin:
                return False
        # rows of a swinging foot see x = 0 and hold trivially; 1e-9 relative slack for round-off
        return bool((self._cones @ x).max() <= 1e-9 * max(x[5], x[11], 1.0))

    def _bounds(self, contact) -> tuple[np.ndarray, np.ndarray]:
        """Lower/upper bounds of the 12 variables for the contact phase."""
        lb = np.full(12, -INF)
        ub = np.full(12, INF)
        for i in range(2):
            if contact[i]:
                lb[6 * i + 5] = self.params.min_normal_force if (contact[0] and contact[1]) else 0.0
            else:
                lb[6 * i : 6 * i + 6] = 0.0
                ub[6 * i : 6 * i + 6] = 0.0
        return lb, ub

    def _solve_osqp(self, w: np.ndarray, x0: np.ndarray, contact):
        self.osqp_calls += 1
        s = self._exact._solver
        if self._osqp_dirty_A:
            A = np.vstack([self._G, self._cones, np.eye(12)])
            s.update_data_mat(P_x=None, P_i=None, A_x=self._a_exact.data(A), A_i=None)
            self._osqp_dirty_A = False
        if self._osqp_dirty_P:
            s.update_data_mat(P_x=self._p_exact.data(np.triu(self._P_exact_now)), P_i=None, A_x=None, A_i=None)
            self._osqp_dirty_P = False
        nb = 6 + 2 * self._nc
        lb, ub = self._bounds(contact)
        self._l_exact[:6] = w
        self._u_exact[:6] = w
        self._l_exact[nb:], self._u_exact[nb:] = lb, ub
        s.update_data_vec(q=None, l=self._l_exact, u=self._u_exact)
        s.warm_start(x=x0, y=None)
        s.solve()
        if s.info.status_val in (1, 2):  # OSQP_SOLVED, OSQP_SOLVED_INACCURATE
            x = s.solution.x.copy()
            self._zero_swing(x, contact)
            return x, "osqp", False
        status = s.info.status
        # infeasible: closest feasible wrenches (force kept, CoP saturated)
        s = self._sat._solver
        if self._sat_dirty:
            s.update_data_mat(
                P_x=self._p_sat.data(np.triu(self._sat_hessian(self._G))),
                P_i=None,
                A_x=self._a_sat.data(np.vstack([self._G[3:], self._cones, np.eye(12)])),
                A_i=None,
            )
            self._sat_dirty = False
        f = self._saturated_force(w[3:], contact)
        self._l_sat[:3] = f
        self._u_sat[:3] = f
        nb = 3 + 2 * self._nc
        self._l_sat[nb:], self._u_sat[nb:] = lb, ub
        s.update_data_vec(q=-self.params.weight_net_moment * self._G[:3].T @ w[:3], l=self._l_sat, u=self._u_sat)
        s.solve()
        x = s.solution.x.copy()
        self._zero_swing(x, contact)
        return x, f"saturated ({status})", True

    def _saturated_force(self, f: np.ndarray, contact) -> np.ndarray:
        """The net force clipped so that some distribution exists: f_z above the minimum normal forces, the
        horizontal force inside a friction pyramid shrunk by 1/sqrt(2) (valid whatever the soles' yaw)."""
        p = self.params
        out = np.array(f, dtype=float)
        out[2] = max(out[2], (2.0 * p.min_normal_force if (contact[0] and contact[1]) else 0.0) + 1.0)
        lim = 0.99 * p.friction * out[2] / math.sqrt(2.0)
        out[0] = min(max(out[0], -lim), lim)
        out[1] = min(max(out[1], -lim), lim)
        return out

    @staticmethod
    def _support_key(poses: np.ndarray, contact) -> bytes:
        """What the closed form depends on: the poses of the feet in contact (a swinging foot carries no wrench, so its
        moving reference does not refactorise the closed form; the OSQP path refreshes the full geometry)."""
        return poses[0].tobytes() if not contact[1] else poses[1].tobytes() if not contact[0] else poses.tobytes()

    @staticmethod
    def _zero_swing(x: np.ndarray, contact) -> None:
        for i in range(2):
            if not contact[i]:
                x[6 * i : 6 * i + 6] = 0.0  # exactly: ADMM leaves ~eps on variables bounded to 0

    def _pressure_ratio(self, n_o: np.ndarray, f: np.ndarray, contact) -> float:
        """Fraction of the way from the left to the right sole of the net wrench's ZMP (0: all on the left)."""
        if not contact[1]:
            return 0.0
        if not contact[0]:
            return 1.0
        if f[2] <= 1e-6:
            return 0.5
        z = wrench_zmp(n_o, f)
        a, b = self._ratio_points[0], self._ratio_points[1]
        d = b - a
        return float(min(max(((z[0] - a[0]) * d[0] + (z[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]), 0.0), 1.0))
