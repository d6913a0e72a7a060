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

from lomanip.dynamics import GRAVITY, lipm_com_acceleration
from lomanip.spatial import cross3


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


def com_acc_command(com_d: np.ndarray, zmp_c: np.ndarray, kappa: float, gamma_d: np.ndarray, omega: float):
    """Command CoM acceleration, eq. (27a): omega^2 (c^d - kappa z^c + gamma^d) (= (27b))."""
    return lipm_com_acceleration(com_d, zmp_c, kappa, gamma_d, omega)


def net_foot_wrench(
    mass: float,
    com: np.ndarray,
    com_acc: np.ndarray,
    hand_positions: np.ndarray,
    hand_moments: np.ndarray,
    hand_forces: np.ndarray,
    gravity: float = GRAVITY,
) -> tuple[np.ndarray, np.ndarray]:
    """Net foot wrench of eq. (28): the feet must supply m (ddc + g) minus the hand forces, with zero angular momentum
    rate about ``com``. Returns (moment about the world origin n_O, force f), both world 3-vectors; hand arrays (H, 3).
    """
    total = mass * (np.asarray(com_acc, dtype=float) + np.array([0.0, 0.0, gravity]))
    f = total - hand_forces.sum(axis=0)
    # sum of moments about c vanishes: (n_O - c x f) + sum((p - c) x f_ex + n_ex) = 0
    n_o = cross3(com, total) - hand_moments.sum(axis=0)
    for p, fe in zip(hand_positions, hand_forces):
        n_o -= cross3(p, fe)
    return n_o, f


def realised_com_acc(
    com: np.ndarray, zmp_c: np.ndarray, kappa_a: float, gamma_a: np.ndarray, omega: float
) -> np.ndarray:
    """The CoM acceleration (4) the robot gets at its measured state when its foot ZMP is z^c and the hands apply the
    measured wrenches (kappa^a, gamma^a): the acceleration (28) is evaluated with, so that the net wrench's CoP is
    exactly z^c."""
    acc = np.zeros(3)
    acc[:2] = lipm_com_acceleration(com[:2], zmp_c, kappa_a, gamma_a, omega)
    return acc
