"""Foot wrench distribution: contact wrench cone, exact distribution inside the support polygon, saturation outside,
single support; and the WrenchDistributionQP LeafSystem."""

import math

import numpy as np
import pytest
import scipy.optimize

from lomanip.dynamics import wrench_zmp
from lomanip.geometry import convex_hull, sole_corners
from lomanip.systems.block import as_block
from lomanip.systems.wrench_qp import WrenchDistributionQP
from lomanip.config import WrenchQpConfig
from lomanip.wrench_distribution import WrenchDistributor, contact_wrench_cone

X, Y, MU = 0.10, 0.04, 0.7
MG = 62.4 * 9.80665
CORNERS = np.array([[X, Y], [-X, Y], [-X, -Y], [X, -Y]])


def corner_wrench(F):
    """Wrench at the sole centre of corner forces F (4, 3)."""
    tz = (CORNERS[:, 0] * F[:, 1] - CORNERS[:, 1] * F[:, 0]).sum()
    return np.array([(CORNERS[:, 1] * F[:, 2]).sum(), -(CORNERS[:, 0] * F[:, 2]).sum(), tz, *F.sum(axis=0)])


def max_yaw_torque_lp(w, sign):
    """max sign * tau_z over corner forces in their friction pyramids producing the other five components of w."""
    c = np.zeros(12)
    A_eq = np.zeros((5, 12))
    for j, (x, y) in enumerate(CORNERS):
        A_eq[0, 3 * j + 2], A_eq[1, 3 * j + 2] = y, -x
        A_eq[2, 3 * j], A_eq[3, 3 * j + 1], A_eq[4, 3 * j + 2] = 1, 1, 1
        c[3 * j + 1], c[3 * j] = -sign * x, sign * y
    A_ub = []
    for j in range(4):
        for k in (0, 1):
            for s in (1, -1):
                row = np.zeros(12)
                row[3 * j + k], row[3 * j + 2] = s, -MU
                A_ub.append(row)
    res = scipy.optimize.linprog(c, A_ub=np.array(A_ub), b_ub=np.zeros(16), A_eq=A_eq, b_eq=w[[0, 1, 3, 4, 5]],
                                 bounds=[(None, None)] * 12)
    return -res.fun if res.status == 0 else None


def test_contact_wrench_cone_is_the_image_of_the_corner_friction_pyramids():
    C = contact_wrench_cone(X, Y, MU)
    rng = np.random.default_rng(0)
    # every wrench of corner forces inside their pyramids satisfies C w <= 0 ...
    for _ in range(2000):
        fz = rng.uniform(0, 100, 4)
        F = np.stack([rng.uniform(-1, 1, 4) * MU * fz, rng.uniform(-1, 1, 4) * MU * fz, fz], axis=1)
        w = corner_wrench(F)
        assert (C @ w).max() <= 1e-9 * w[5]
    # ... and the yaw-torque rows are tight: their bounds equal the LP's extreme yaw torques
    for _ in range(100):
        fz = rng.uniform(10, 100)
        w = np.array([rng.uniform(-0.9, 0.9) * Y * fz, rng.uniform(-0.9, 0.9) * X * fz, 0.0,
                      *(rng.uniform(-0.9, 0.9, 2) * MU * fz), fz])
        rows = C[8:]
        rest = rows[:, [0, 1, 3, 4, 5]] @ w[[0, 1, 3, 4, 5]]
        tz_max = min(-rest[rows[:, 2] > 0])
        tz_min = max(rest[rows[:, 2] < 0])
        assert tz_max == pytest.approx(max_yaw_torque_lp(w, +1), abs=1e-9)
        assert tz_min == pytest.approx(-max_yaw_torque_lp(w, -1), abs=1e-9)


def random_feet(rng):
    yaw = rng.uniform(-0.3, 0.3)
    left = np.array([rng.uniform(-0.05, 0.05), 0.105 + rng.uniform(-0.02, 0.05), 0, 0, 0, yaw + rng.uniform(-0.2, 0.2)])
    right = np.array([rng.uniform(-0.05, 0.05), -0.105 - rng.uniform(-0.02, 0.05), 0, 0, 0, yaw + rng.uniform(-0.2, 0.2)])
    return np.stack([left, right])


def hull_of(poses):
    return convex_hull(np.concatenate([sole_corners(p, X, Y) for p in poses]))


def inward_distance(p, hull):
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.stack([-edges[:, 1], edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1)[:, None]
    return float(np.einsum("ij,ij->i", p - hull, normals).min())


def check_feasible(sol, tol_cop=1e-4, tol_f=1e-4 * MG):
    """Inside the friction pyramid, CoP inside the sole, whole cone: to the solver's tolerance (1e-4 of the weight,
    0.1 mm)."""
    for i in range(2):
        tau, f = sol.local[i, :3], sol.local[i, 3:]
        if f[2] == 0.0:
            continue
        assert abs(f[0]) <= MU * f[2] + tol_f and abs(f[1]) <= MU * f[2] + tol_f
        assert abs(sol.cop[i, 0]) <= X + tol_cop and abs(sol.cop[i, 1]) <= Y + tol_cop
        C = contact_wrench_cone(X, Y, MU)
        assert (C @ sol.local[i]).max() <= tol_f


def net_of(sol, poses):
    f = sol.world[:, 3:].sum(axis=0)
    n = sum(sol.world[i, :3] + np.cross(poses[i, :3], sol.world[i, 3:]) for i in range(2))
    return np.concatenate([n, f])


def test_double_support_distributes_any_feasible_net_wrench_exactly():
    wd = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y)
    rng = np.random.default_rng(1)
    cases = 0
    while cases < 600:
        poses = random_feet(rng)
        hull = hull_of(poses)
        lo, hi = hull.min(axis=0), hull.max(axis=0)
        z = rng.uniform(lo, hi)
        if inward_distance(z, hull) < 0.01:  # 1 cm inside: room for the 15 N minimum on the other foot
            continue
        f = np.array([*rng.uniform(-0.3, 0.3, 2) * MU * MG, MG * rng.uniform(0.8, 1.2)])
        n = np.cross(np.array([*z, 0.0]), f) + np.array([0, 0, rng.uniform(-2, 2)])
        w = np.concatenate([n, f])
        sol = wd.solve(w, poses, (1, 1))
        assert not sol.saturated, (z, poses)
        assert np.abs(net_of(sol, poses) - w).max() <= 1e-4 * np.linalg.norm(w)
        check_feasible(sol)
        assert sol.local[:, 5].min() >= 15.0 - 1e-4 * MG
        cases += 1


def test_zmp_outside_the_hull_is_saturated_onto_it_and_flagged():
    wd = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y)
    poses = np.array([[0.0, 0.105, 0, 0, 0, 0], [0.0, -0.105, 0, 0, 0, 0]])
    hull = hull_of(poses)
    # the 15 N minimum on the other foot keeps the ZMP this far inside the outer edges (left sole's edge at 0.145 m,
    # right sole's inner edge at -0.065 m)
    margin = 15.0 * (0.145 + 0.065) / MG
    for z in ([0.15, 0.0], [-0.2, 0.05], [0.0, 0.3], [0.12, -0.16]):
        f = np.array([0.0, 0.0, MG])
        w = np.concatenate([np.cross(np.array([*z, 0.0]), f), f])
        sol = wd.solve(w, poses, (1, 1))
        assert sol.saturated
        net = net_of(sol, poses)
        np.testing.assert_allclose(net[3:], f, rtol=1e-3, atol=1e-6)  # the force is kept
        zmp = wrench_zmp(net[:3], net[3:])
        assert abs(inward_distance(zmp, hull)) < margin + 1e-3  # on the boundary
        # and it is as close to the requested ZMP as the nearest point of the hull (to the margin and 1 mm)
        nearest = np.clip(z, hull.min(axis=0), hull.max(axis=0))  # the hull is a box here
        assert np.linalg.norm(zmp - z) <= np.linalg.norm(nearest - z) + margin + 1e-3
        check_feasible(sol)


def test_single_support_uses_the_support_foot_only():
    wd = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y)
    poses = np.array([[0.02, 0.105, 0, 0, 0, 0.1], [0.0, -0.105, 0.03, 0, 0, 0]])
    rng = np.random.default_rng(2)
    for _ in range(100):
        z = poses[0, :2] + rng.uniform(-0.5, 0.5, 2) * [X, Y]
        f = np.array([*rng.uniform(-0.2, 0.2, 2) * MG, MG])
        w = np.concatenate([np.cross(np.array([*z, 0.0]), f), f])
        sol = wd.solve(w, poses, (1, 0))
        assert not sol.saturated
        np.testing.assert_array_equal(sol.local[1], np.zeros(6))
        np.testing.assert_allclose(net_of(sol, poses), w, rtol=1e-9, atol=1e-9)
    # a ZMP off the support sole is saturated onto it
    z = poses[0, :2] + [0.3, 0.0]
    f = np.array([0.0, 0.0, MG])
    sol = wd.solve(np.concatenate([np.cross(np.array([*z, 0.0]), f), f]), poses, (1, 0))
    assert sol.saturated and sol.cop[0, 0] == pytest.approx(X, abs=1e-3)
    np.testing.assert_array_equal(sol.local[1], np.zeros(6))


def test_leaf_system_ports():
    sys = as_block("qp", WrenchDistributionQP(WrenchQpConfig(friction=MU), X, Y))
    ctx = sys.CreateDefaultContext()
    left = [0.0, 0.105, 0.0, 0.0, 0.0, math.radians(10)]
    right = [0.0, -0.105, 0.0, 0.0, 0.0, 0.0]
    f = np.array([10.0, 0.0, MG])
    z = np.array([0.01, 0.03, 0.0])
    sys.GetInputPort("net_wrench").FixValue(ctx, np.concatenate([np.cross(z, f), f]))
    sys.GetInputPort("left_foot_pose").FixValue(ctx, left)
    sys.GetInputPort("right_foot_pose").FixValue(ctx, right)
    sys.GetInputPort("contact_phase").FixValue(ctx, [1.0, 1.0])
    wl, wr = sys.GetOutputPort("left_foot_wrench").Eval(ctx), sys.GetOutputPort("right_foot_wrench").Eval(ctx)
    np.testing.assert_allclose(wl[3:] + wr[3:], f, rtol=1e-6, atol=1e-9)
    # and the moments: the foot wrenches (about their sole centres) add up to the net moment about the origin, so
    # their ZMP is the net wrench's
    n = wl[:3] + np.cross(left[:3], wl[3:]) + wr[:3] + np.cross(right[:3], wr[3:])
    np.testing.assert_allclose(n, np.cross(z, f), atol=1e-6)
    np.testing.assert_allclose(wrench_zmp(n, wl[3:] + wr[3:]), z[:2], atol=1e-9)
    assert wl[5] > wr[5]  # the ZMP is on the left of the midpoint
    sole = sys.GetOutputPort("left_foot_wrench_sole").Eval(ctx)
    c, s = math.cos(math.radians(10)), math.sin(math.radians(10))
    np.testing.assert_allclose(sole[3:5], [c * wl[3] + s * wl[4], -s * wl[3] + c * wl[4]], atol=1e-9)  # R^T f
    cop = sys.GetOutputPort("left_cop").Eval(ctx)
    np.testing.assert_allclose(cop, [-sole[1] / sole[5], sole[0] / sole[5]], rtol=1e-12)
    assert sys.GetOutputPort("saturated").Eval(ctx)[0] == 0.0


def test_a_moving_swing_foot_refactorises_nothing_but_osqp_sees_the_current_feet():
    """Single support with the swing foot's reference moving every tick: the closed form is not rebuilt (its matrices
    depend on the support foot only); when OSQP runs, its net-wrench map is that of the current poses, and the
    solution equals a fresh distributor's."""
    wd = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y)
    builds = []
    rebuild = wd._set_geometry
    wd._set_geometry = lambda poses, contact: (builds.append(poses.copy()), rebuild(poses, contact))
    support = np.array([0.0, 0.1, 0.0, 0.0, 0.0, 0.2])
    inside = np.concatenate([np.cross([0.0, 0.1, 0.0], [0.0, 0.0, MG]), [0.0, 0.0, MG]])
    outside = np.concatenate([np.cross([0.3, 0.1, 0.0], [0.0, 0.0, MG]), [0.0, 0.0, MG]])  # CoP beyond the toe
    for k in range(20):
        swing = np.array([0.1 * k / 20, -0.1, 0.05, 0.0, 0.1 * k / 20, 0.0])
        poses = np.stack([support, swing])
        sol = wd.solve(inside, poses, (True, False))
        assert sol.status == "closed form"
        np.testing.assert_array_equal(sol.world[1], 0.0)
    assert len(builds) == 1
    swing = np.array([0.2, -0.1, 0.05, 0.1, 0.2, 0.3])
    poses = np.stack([support, swing])
    sol = wd.solve(outside, poses, (True, False))
    assert sol.status != "closed form" and len(builds) == 2
    np.testing.assert_array_equal(builds[-1], poses)
    fresh = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y).solve(outside, poses, (True, False))
    np.testing.assert_allclose(sol.world, fresh.world, atol=1e-6)


def test_cost_point_ankle_weighs_torques_about_the_ankles_and_splits_the_load_between_them():
    """Feet staggered 0.2 m in x, the ZMP at their midpoint. About the sole centres (default) the split is even and
    the CoPs sit on the centres; with ``cost_point: ankle`` (JVRC-1's ankles 3.1 cm behind the sole centres, as
    mc_rtc) the pressure ratio is the ZMP's place between the ankles and the CoPs move towards them."""
    poses = np.array([[0.1, 0.1, 0, 0, 0, 0], [-0.1, -0.1, 0, 0, 0, 0]], float)
    w = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 600.0])  # 600 N, ZMP at the origin
    ankles = np.array([[-0.031, 0.0, 0.1077], [-0.031, 0.0, 0.1077]])
    sole = WrenchDistributor(WrenchQpConfig(friction=MU), X, Y, ankle_offsets=ankles).solve(w, poses, (1, 1))
    np.testing.assert_allclose(sole.local[:, 5], [300.0, 300.0], atol=0.5)
    np.testing.assert_allclose(sole.cop, 0.0, atol=1e-4)
    ankle = WrenchDistributor(WrenchQpConfig(friction=MU, cost_point="ankle"), X, Y, ankle_offsets=ankles)
    sol = ankle.solve(w, poses, (1, 1))
    a_l, a_r = np.array([0.1 - 0.031, 0.1]), np.array([-0.1 - 0.031, -0.1])  # the ankles in world
    r = -a_l @ (a_r - a_l) / ((a_r - a_l) @ (a_r - a_l))  # the ZMP's place from the left ankle to the right one
    np.testing.assert_allclose(sol.local[:, 5], [600.0 * (1 - r), 600.0 * r], atol=2.0)  # 346.5 / 253.5 N
    assert np.abs(net_of(sol, poses) - w).max() <= 1e-6 * 600.0
    assert sol.cop[0, 0] < -0.005 and sol.cop[1, 0] < -0.005, sol.cop  # both behind their sole centres
    # what the cost weighs: the pitch torques about the ankles, lower than the default's
    about_ankle = lambda s: s.local[:, 1] - 0.031 * s.local[:, 5]  # noqa: E731  tau_y - (d x f)_y, d = (-0.031, 0, 0)
    assert np.sum(about_ankle(sol) ** 2) < 0.5 * np.sum(about_ankle(sole) ** 2)
    with pytest.raises(ValueError, match="ankle_offsets"):
        WrenchDistributor(WrenchQpConfig(cost_point="ankle"), X, Y)
