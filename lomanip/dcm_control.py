"""DCM stabilizer with external-force error compensation: Murooka et al. 2021, section V. Pure numpy.

Notation: *^d desired (PG), *^a actual (measured), *^c command; bar(*) = *^a - *^d. Horizontal 2-vectors.

- (17)     gamma_bar = gamma_bar_L + gamma_bar_H (low-pass split, see ``low_pass_step``)
- (18)-(19) CoM strategy: c'^d = c^d - gamma_bar_L, xi'^d = xi^d - gamma_bar_L, xi_bar' = xi^a - xi'^d
- (25)     k_tilde = k / kappa
- (22)/(26) z^c = z^d + k_tilde_p xi_bar' + k_tilde_i int(xi_bar') + k_tilde_d dxi_bar'
                  + gamma_bar_H / kappa + dgamma_bar_H / (kappa rho)
- (27)     ddc^c = omega^2 (c^d - kappa z^c + gamma^d)
- (28)     net foot wrench realising a foot ZMP z^c, moments about the measured CoM
"""

from __future__ import annotations

import math

import numpy as np

from lomanip.dynamics import GRAVITY


def low_pass_gain(dt: float, period: float) -> float:
    """a = 1 - exp(-dt / T) of the first-order low-pass y += a (x - y): the exact discretisation of
    T dy/dt = x - y for an input held over the tick, so that the filter's time constant is T at every controller
    period (mc_rtc's a = dt / T is its first-order approximation, 10 % larger at dt = T / 5). T = 0 passes x through."""
    return 1.0 if period <= 0.0 else -math.expm1(-dt / period)


def rate_gain(gain: float, dt: float) -> float:
    """The per-second gain k' = (1 - exp(-K dt)) / dt that, applied for one tick of an integrator
    (e += -k' e dt), leaves the error exp(-K dt) e: the exact discretisation of de/dt = -K e, so that a feedback of
    time constant 1 / K is the same at every period (K dt itself would overshoot once K dt > 1)."""
    return gain if gain <= 0.0 else -math.expm1(-gain * dt) / dt


def decay_factor(dt: float, period: float) -> float:
    """exp(-dt / T): what is left after one tick of dy/dt = -y / T (0 when T = 0)."""
    return 0.0 if period <= 0.0 else math.exp(-dt / period)


def low_pass_step(y: np.ndarray, x: np.ndarray, dt: float, period: float) -> np.ndarray:
    """One step of the first-order low-pass T dy/dt = x - y, exactly discretised (``low_pass_gain``)."""
    if period <= 0.0:
        return np.array(x, dtype=float, copy=True)
    return y + low_pass_gain(dt, period) * (x - y)


def low_pass_floats(y, x, gain: float) -> list:
    """``low_pass_step`` in float arithmetic for one tick's few values: y + gain (x - y), with ``gain`` from
    ``low_pass_gain`` (1: T = 0, x passes through as it is)."""
    if gain >= 1.0:
        return list(x)
    return [a + gain * (b - a) for a, b in zip(y, x)]


def feedback_gains(k_p: float, k_i: float, k_d: float, kappa: float, scale_by_kappa: bool = True):
    """Gains (k_tilde_p, k_tilde_i, k_tilde_d) of (22). With ``scale_by_kappa``, eq. (25): k_tilde = k / kappa, so the
    closed loop (23) matches the conventional one (24) with gains k for any kappa."""
    s = 1.0 / kappa if scale_by_kappa else 1.0
    return k_p * s, k_i * s, k_d * s


def dcm_error_rate(dcm_error: np.ndarray, zmp_error: np.ndarray, gamma_error: np.ndarray, kappa: float, omega: float):
    """d/dt of the DCM error from its dynamics (14): omega (xi_bar - kappa z_bar^a + gamma_bar^a), using the measured
    ZMP instead of differentiating a noisy DCM."""
    return omega * (dcm_error - kappa * zmp_error + gamma_error)


def zmp_command(
    zmp_d: np.ndarray,
    dcm_error: np.ndarray,
    dcm_error_integral: np.ndarray,
    dcm_error_rate_: np.ndarray,
    gamma_h: np.ndarray,
    gamma_h_rate: np.ndarray,
    kappa: float,
    rho: float,
    gains: tuple[float, float, float],
) -> np.ndarray:
    """Command ZMP, eq. (26) (i.e. (22) added to z^d). ``gains`` = (k_tilde_p, k_tilde_i, k_tilde_d) from
    ``feedback_gains``; ``dcm_error`` is xi_bar' of (19b)."""
    kp, ki, kd = gains
    return (
        zmp_d
        + kp * dcm_error
        + ki * dcm_error_integral
        + kd * dcm_error_rate_
        + gamma_h / kappa
        + gamma_h_rate / (kappa * rho)
    )


def com_acc_command(com_d, zmp_c, kappa: float, gamma_d, omega: float):
    """Command CoM acceleration, eq. (27a): omega^2 (c^d - kappa z^c + gamma^d) (= (27b)); floats (one axis) or
    arrays."""
    return omega * omega * (com_d - kappa * zmp_c + gamma_d)


def net_foot_wrench(mass: float, com, com_acc, hands, gravity: float = GRAVITY) -> tuple[tuple, tuple]:
    """Net foot wrench of eq. (28): the feet must supply m (ddc + g) minus the hand forces, with zero angular momentum
    rate about ``com``. ``com``, ``com_acc`` 3 floats; ``hands`` a sequence of (position, moment, force) 3-sequences
    acting on the robot (world). Returns (moment about the world origin n_O, force f), 3 floats each; float
    arithmetic (one tick's handful of cross products)."""
    cx, cy, cz = com
    tx, ty, tz = mass * com_acc[0], mass * com_acc[1], mass * (com_acc[2] + gravity)
    fx, fy, fz = tx, ty, tz
    # sum of moments about c vanishes: (n_O - c x f) + sum((p - c) x f_ex + n_ex) = 0, i.e.
    # n_O = c x total - sum(n_ex + p x f_ex)
    nx, ny, nz = cy * tz - cz * ty, cz * tx - cx * tz, cx * ty - cy * tx
    for (px, py, pz), (mx, my, mz), (ex, ey, ez) in hands:
        fx, fy, fz = fx - ex, fy - ey, fz - ez
        nx -= mx + py * ez - pz * ey
        ny -= my + pz * ex - px * ez
        nz -= mz + px * ey - py * ex
    return (nx, ny, nz), (fx, fy, fz)


def realised_com_acc(com, zmp_c, kappa_a: float, gamma_a, omega: float) -> tuple[float, float, float]:
    """The CoM acceleration (4) the robot gets at its measured state when its foot ZMP is z^c and the hands apply the
    measured wrenches (kappa^a, gamma^a): the acceleration (28) is evaluated with, so that the net wrench's CoP is
    exactly z^c. ``com`` (its x, y used), ``zmp_c``, ``gamma_a``: sequences of floats; 3 floats, z = 0."""
    return (com_acc_command(com[0], zmp_c[0], kappa_a, gamma_a[0], omega),
            com_acc_command(com[1], zmp_c[1], kappa_a, gamma_a[1], omega), 0.0)
