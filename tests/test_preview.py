"""Preview gains (12) of the discrete LIPM (10) and cost (11)."""

import numpy as np
import pytest
import scipy.linalg

from lomanip.dynamics import omega
from lomanip.preview import lipm_jerk_model, preview_gains

W = omega(0.825)


@pytest.mark.parametrize("dt,horizon", [(0.002, 2.0), (0.005, 2.0), (0.01, 1.6)])
def test_preview_gains_decay_within_horizon(dt, horizon):
    g = preview_gains(dt, W, horizon)
    k = np.abs(g.K_ff)
    # the per-sample gains (all but the last, which also carries the held-reference tail) decay below 1 % of K_ff[1]
    assert k[-2] < 0.01 * k[0]
    assert np.all(k[int(0.9 * k.size) : -1] < 0.01 * k[0])
    # the last gain sums the tail of a reference held constant: small too
    assert k[-1] < 0.01 * k[0]
    # a constant reference r held forever is an equilibrium at c = r: sum K_ff = K_fb[0]
    assert g.K_ff.sum() == pytest.approx(g.K_fb[0], rel=1e-9)


def test_riccati_solution_is_stabilising():
    g = preview_gains(0.002, W, 2.0)
    A_cl = g.A - g.B @ g.K_fb[None, :]
    assert np.abs(np.linalg.eigvals(A_cl)).max() < 1.0
    # P solves the DARE
    Qx = g.C.T @ g.C
    res = g.A.T @ g.P @ g.A - g.P + Qx - g.A.T @ g.P @ g.B @ np.linalg.solve(1e-8 + g.B.T @ g.P @ g.B, g.B.T @ g.P @ g.A)
    assert np.abs(res).max() < 1e-9 * np.abs(g.P).max()


@pytest.mark.parametrize("dt", [0.002, 0.005])
def test_step_in_ext_zmp_reference_is_tracked(dt):
    """On the discrete model (10): < 1 mm error from 1 s after a 10 cm step in the reference."""
    g = preview_gains(dt, W, 2.0)
    n_h = g.horizon_steps
    t_step, t_end = 2.0, 5.0
    n = int(round(t_end / dt))
    ref = np.where(np.arange(n + n_h + 1) * dt >= t_step, 0.1, 0.0)
    x = np.zeros(3)
    z = np.empty(n)
    for k in range(n):
        z[k] = g.output(x)
        x = g.step(x, ref[k + 1 : k + 1 + n_h])
    t = np.arange(n) * dt
    err = np.abs(z - ref[:n])
    assert err[t >= t_step + 1.0].max() < 1e-3
    # and the preview anticipates: the CoM starts to move before the step
    assert np.abs(z[(t > t_step - 0.5) & (t < t_step)]).max() > 1e-4


def brute_force_first_input(A, B, C, x0, window, M, Q=1.0, R=1e-8):
    """Minimise (11) over M steps by dense least squares, the reference held at window[-1] after the window."""
    n_h = window.size
    r = np.concatenate([window, np.full(M - n_h, window[-1])])  # r[j-1] = z_hat_ref[k + j]
    CAB = np.empty(M)
    CAx = np.empty(M)
    Ap = np.eye(3)
    for m in range(M):
        CAB[m] = (C @ Ap @ B)[0, 0]  # C A^m B
        Ap = A @ Ap
        CAx[m] = (C @ Ap @ x0)[0]  # C A^(m+1) x0
    G = scipy.linalg.toeplitz(CAB, np.zeros(M))  # y_j = sum_{i<j} C A^(j-1-i) B u_i
    H = np.vstack([np.sqrt(Q) * G, np.sqrt(R) * np.eye(M)])
    b = np.concatenate([np.sqrt(Q) * (r - CAx), np.zeros(M)])
    return np.linalg.lstsq(H, b, rcond=None)[0][0]


@pytest.mark.parametrize("dt,horizon", [(0.01, 1.6), (0.005, 2.0)])
def test_preview_law_is_the_optimum_of_the_cost(dt, horizon):
    g = preview_gains(dt, W, horizon)
    A, B, C = lipm_jerk_model(dt, W)
    n_h = g.horizon_steps
    rng = np.random.default_rng(4)
    M = n_h + int(round(6.0 / dt))
    for _ in range(4):
        x0 = rng.normal(size=3) * [0.05, 0.2, 1.0]
        window = np.cumsum(rng.normal(size=n_h)) * 0.005  # a random, ZMP-like wandering reference
        u_preview = float(g.input(x0, window))
        u_bf = brute_force_first_input(A, B, C, x0, window, M)
        assert u_preview == pytest.approx(u_bf, rel=1e-4)


def test_vectorised_axes_match_single_axis():
    g = preview_gains(0.005, W, 2.0)
    rng = np.random.default_rng(5)
    x = rng.normal(size=(3, 2))
    ref = rng.normal(size=(g.horizon_steps, 2))
    u = g.input(x, ref)
    for ax in range(2):
        assert u[ax] == pytest.approx(float(g.input(x[:, ax], ref[:, ax])), rel=1e-12)


def test_bad_parameters():
    with pytest.raises(ValueError, match="R must be > 0"):
        preview_gains(0.005, W, 2.0, R=0.0)
    with pytest.raises(ValueError, match="horizon"):
        preview_gains(0.005, W, 0.001)
    with pytest.raises(ValueError, match="dt must be > 0"):
        lipm_jerk_model(-1.0, W)
