"""Eqs. (3)-(9) against the Newton-Euler equation (1)."""

import numpy as np
import pytest

from lomanip import dynamics as dyn
from lomanip.dynamics import ExternalWrench

M = 62.4


def random_wrenches(rng, n):
    return [
        ExternalWrench(
            position=rng.uniform([-0.5, -0.6, 0.3], [0.8, 0.6, 1.4]),
            force=rng.uniform(-80.0, 80.0, 3),
            moment=rng.uniform(-10.0, 10.0, 3),
        )
        for _ in range(n)
    ]


def test_lipm_with_external_forces_matches_newton_euler():
    """ddc from (4) makes the foot reaction of (1) have zero horizontal moment about z: z really is the ZMP."""
    rng = np.random.default_rng(1)
    worst = 0.0
    for trial in range(300):
        c = rng.uniform([-0.3, -0.3, 0.6], [0.3, 0.3, 1.0])
        z = np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.05, 0.1)])  # ZMP on a floor of any height
        ddc_z = rng.uniform(-2.0, 2.0)
        ws = random_wrenches(rng, int(rng.integers(1, 4)))
        kappa, gamma = dyn.zmp_scale_offset(M, ws, zmp_height=z[2], com_acc_z=ddc_z)
        w = dyn.omega(c[2], z[2], ddc_z)
        ddc_xy = dyn.lipm_com_acceleration(c[:2], z[:2], kappa, gamma, w)  # eq. (4)
        ddc = np.array([*ddc_xy, ddc_z])
        # Newton-Euler (1) with dL_c = 0: foot force and the moment the feet must apply about z.
        f_ext = sum(wr.force for wr in ws)
        f_Z = M * (ddc + np.array([0.0, 0.0, dyn.GRAVITY])) - f_ext
        ext_moment = sum(np.cross(wr.position - c, wr.force) + wr.moment for wr in ws)
        n_Z = -np.cross(z - c, f_Z) - ext_moment
        scale = np.linalg.norm(np.cross(z - c, f_Z)) + np.linalg.norm(ext_moment)
        worst = max(worst, np.abs(n_Z[:2]).max() / scale)
    assert worst < 1e-9


def test_no_forces_gives_unit_scale_and_zero_offset():
    kappa, gamma = dyn.zmp_scale_offset(M, [], zmp_height=0.0)
    assert kappa == 1.0
    np.testing.assert_array_equal(gamma, [0.0, 0.0])


def test_ext_zmp_inverse_vectorised():
    rng = np.random.default_rng(2)
    z = rng.uniform(-0.3, 0.3, (7, 5, 2))
    kappa = rng.uniform(0.5, 1.5, (7, 5))
    gamma = rng.uniform(-0.1, 0.1, (7, 5, 2))
    zh = dyn.ext_zmp(z, kappa, gamma)
    assert np.abs(dyn.zmp_from_ext_zmp(zh, kappa, gamma) - z).max() < 1e-12
    np.testing.assert_allclose(zh[3, 2], kappa[3, 2] * z[3, 2] - gamma[3, 2], atol=1e-15)  # eq. (9)


def test_kappa_and_gamma_hand_computed():
    # 60 N pushing the robot backward at hand height 0.85 m, split on two hands; 240 N upward on the hands at x = 0.3
    ws = [ExternalWrench([0.3, 0.25, 0.85], [-30.0, 0.0, 120.0], [0.0, 0.0, 0.0]),
          ExternalWrench([0.3, -0.25, 0.85], [-30.0, 0.0, 120.0], [0.0, 0.0, 0.0])]
    kappa, gamma = dyn.zmp_scale_offset(M, ws, zmp_height=0.0)
    zeta = M * dyn.GRAVITY
    assert kappa == pytest.approx(1.0 - 240.0 / zeta, rel=1e-14)
    assert gamma[0] == pytest.approx((2 * 0.85 * -30.0 - 2 * 0.3 * 120.0) / zeta, rel=1e-14)
    assert gamma[1] == pytest.approx(0.0, abs=1e-15)  # symmetric hands
    # moments enter (3e) with +n_y and (3f) with -n_x
    _, g2 = dyn.zmp_scale_offset(M, [ExternalWrench([0, 0, 1.0], [0, 0, 0], [2.0, 3.0, 0.0])], zmp_height=0.0)
    np.testing.assert_allclose(g2, [3.0 / zeta, -2.0 / zeta], rtol=1e-14)


def test_dcm_and_its_rate_match_lipm():
    """xi = c + dc/omega (6) evolves by (8) when c follows (4)."""
    rng = np.random.default_rng(3)
    w = dyn.omega(0.825)
    c, dc, z = rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    kappa, gamma = 0.8, np.array([0.02, -0.01])
    ddc = dyn.lipm_com_acceleration(c, z, kappa, gamma, w)
    dxi_from_lipm = dc + ddc / w
    np.testing.assert_allclose(dyn.dcm_rate(dyn.dcm(c, dc, w), z, kappa, gamma, w), dxi_from_lipm, rtol=1e-12)


def test_kappa_nonpositive_is_rejected_with_numbers():
    up = M * dyn.GRAVITY / 2 + 1.0
    ws = [ExternalWrench([0.3, y, 0.9], [0.0, 0.0, up], [0.0, 0.0, 0.0]) for y in (0.25, -0.25)]
    with pytest.raises(ValueError, match=r"kappa = -.* <= 0.*sum f_z = 613\.9"):
        dyn.zmp_scale_offset(M, ws, zmp_height=0.0)


def test_bad_inputs():
    with pytest.raises(ValueError, match="position must be a 3-vector"):
        ExternalWrench([0.0, 1.0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="CoM height"):
        dyn.omega(0.0, 0.1)


def test_the_float_kernels_of_3d_3f_and_the_hand_layout_are_the_array_forms():
    """One tick's float forms (the estimator's and the stabilizer's hot path) give the vectorised forms' values."""
    from lomanip.dynamics import zmp_scale_offset_arrays, zmp_scale_offset_floats
    from lomanip.layouts import hand_wrench_triples, pack_hand_wrenches, unpack_hand_wrenches

    rng = np.random.default_rng(11)
    for _ in range(20):
        p, n, f = rng.uniform(-1, 1, (2, 3)), rng.uniform(-5, 5, (2, 3)), rng.uniform(-80, 80, (2, 3))
        packed = pack_hand_wrenches(p, n, f).tolist()
        triples = hand_wrench_triples(packed)
        for got, want in zip(zip(*triples), unpack_hand_wrenches(np.array(packed))):
            np.testing.assert_array_equal(np.array(got), want)
        kappa, gamma = zmp_scale_offset_arrays(62.0, p, f, n, 0.0, check=False)
        np.testing.assert_allclose(zmp_scale_offset_floats(62.0, triples), [kappa, *gamma], rtol=1e-13, atol=1e-15)
