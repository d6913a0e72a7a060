"""Bipedal dynamics with external (hand) wrenches: Murooka et al. 2021, section III.

Pure numpy; every function here is used by the pattern generator, the stabilizer and the estimator, so the paper's
formulas are written exactly once:

- omega, eq. (3c)
- ZMP scale kappa and offset gamma, eqs. (3d)-(3f)
- LIPM with external forces, eq. (4)
- DCM, eq. (6), and its rate, eq. (8)
- ext-ZMP, eq. (9), and its inverse

Conventions: world frame, z up, SI units. A wrench "acts on the robot" (it is what a wrist force sensor reads, expressed
in world); ``moment`` is the pure moment at ``position``. Horizontal quantities (ZMP, gamma, DCM) are 2-vectors (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

GRAVITY = 9.80665
# the smallest ZMP scale the controller works with: kappa -> 0 means the hands carry the robot's whole weight and
# the feet none (eq. 3d); plans below it are rejected and measured values are saturated at it
KAPPA_MIN = 0.05


@dataclass(frozen=True)
class ExternalWrench:
    """A wrench acting on the robot at ``position`` (world frame, 3-vectors): force [N] and pure moment [N m]."""

    position: np.ndarray
    force: np.ndarray
    moment: np.ndarray

    def __post_init__(self):
        for name in ("position", "force", "moment"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,):
                raise ValueError(f"ExternalWrench.{name} must be a 3-vector, got shape {value.shape}")
            object.__setattr__(self, name, value)


def omega(com_height: float, zmp_height: float = 0.0, com_acc_z: float = 0.0, gravity: float = GRAVITY) -> float:
    """Natural frequency of the LIPM, eq. (3c): sqrt((ddc_z + g) / (c_z - z_z))."""
    dz = com_height - zmp_height
    if dz <= 0.0:
        raise ValueError(f"omega: CoM height above the ZMP must be > 0, got c_z - z_z = {dz}")
    acc = com_acc_z + gravity
    if acc <= 0.0:
        raise ValueError(f"omega: ddc_z + g must be > 0, got {acc}")
    return float(np.sqrt(acc / dz))


def zmp_scale_offset_arrays(
    mass: float,
    positions: np.ndarray,
    forces: np.ndarray,
    moments: np.ndarray,
    zmp_height: float | np.ndarray,
    com_acc_z: float | np.ndarray = 0.0,
    gravity: float = GRAVITY,
    check: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised eqs. (3d)-(3f).

    ``positions``, ``forces``, ``moments`` have shape (..., H, 3) for H contacts (H may be 0); ``zmp_height`` and
    ``com_acc_z`` broadcast against the leading dimensions (...). Returns kappa (...) and gamma (..., 2).
    Raises ValueError when some kappa <= 0 (the contacts carry the robot's weight or more: outside the model), unless
    ``check`` is False (for measured wrenches at run time, where the caller saturates kappa itself).
    """
    if mass <= 0.0:
        raise ValueError(f"zmp_scale_offset: mass must be > 0, got {mass}")
    p = np.asarray(positions, dtype=float)
    f = np.asarray(forces, dtype=float)
    n = np.asarray(moments, dtype=float)
    zeta = mass * (np.asarray(com_acc_z, dtype=float) + gravity)  # (3d)
    zz = np.asarray(zmp_height, dtype=float)
    fz = f[..., 2]
    fz_sum = fz.sum(axis=-1)
    kappa = 1.0 - fz_sum / zeta  # (3d)
    lever = p[..., 2] - zz[..., None]
    gamma = np.empty(kappa.shape + (2,))
    gamma[..., 0] = (lever * f[..., 0] - p[..., 0] * fz + n[..., 1]).sum(axis=-1) / zeta  # (3e)
    gamma[..., 1] = (lever * f[..., 1] - p[..., 1] * fz - n[..., 0]).sum(axis=-1) / zeta  # (3f)
    if check and np.any(kappa <= 0.0):
        kappa_b, fz_b, zeta_b = np.broadcast_arrays(kappa, fz_sum, zeta)
        i = np.unravel_index(np.argmin(kappa_b), kappa_b.shape)
        raise ValueError(
            f"ZMP scale kappa = {kappa_b[i]:.4g} <= 0: the external contacts push the robot up with "
            f"sum f_z = {fz_b[i]:.4g} N >= m (ddc_z + g) = {zeta_b[i]:.4g} N, i.e. they carry the robot's weight or "
            "more; the LIPM with external forces (eq. 3d) does not hold there"
        )
    return kappa, gamma


def zmp_scale_offset_floats(mass: float, contacts, gravity: float = GRAVITY) -> tuple[float, float, float]:
    """Eqs. (3d)-(3f) for one tick, in float arithmetic (no numpy call: the estimator's and the stabilizer's hot
    path; ``zmp_scale_offset_arrays`` is the vectorised form the planners use over a horizon): ``contacts`` a sequence
    of (position, moment, force) 3-sequences, ZMP height 0 and no vertical CoM acceleration. Returns
    (kappa, gamma_x, gamma_y); kappa is not checked (measured wrenches: the caller saturates it)."""
    zeta = mass * gravity  # (3d)
    fz = gx = gy = 0.0
    for p, n, f in contacts:
        fz += f[2]
        gx += p[2] * f[0] - p[0] * f[2] + n[1]  # (3e)
        gy += p[2] * f[1] - p[1] * f[2] - n[0]  # (3f)
    return 1.0 - fz / zeta, gx / zeta, gy / zeta


def zmp_scale_offset(
    mass: float,
    wrenches: Iterable[ExternalWrench],
    zmp_height: float,
    com_acc_z: float = 0.0,
    gravity: float = GRAVITY,
) -> tuple[float, np.ndarray]:
    """ZMP scale kappa (3d) and offset gamma (3e)-(3f) for any number of external contacts.

    Returns (kappa, gamma) with gamma a 2-vector. No wrenches gives kappa = 1, gamma = 0.
    """
    ws: Sequence[ExternalWrench] = list(wrenches)
    positions = np.array([w.position for w in ws]).reshape(len(ws), 3)
    forces = np.array([w.force for w in ws]).reshape(len(ws), 3)
    moments = np.array([w.moment for w in ws]).reshape(len(ws), 3)
    kappa, gamma = zmp_scale_offset_arrays(mass, positions, forces, moments, zmp_height, com_acc_z, gravity)
    return float(kappa), gamma


def ext_zmp(zmp: np.ndarray, kappa: np.ndarray | float, gamma: np.ndarray) -> np.ndarray:
    """ext-ZMP, eq. (9): z_hat = kappa z - gamma. ``zmp`` and ``gamma`` (..., 2), ``kappa`` (...)."""
    return np.asarray(kappa)[..., None] * np.asarray(zmp) - np.asarray(gamma)


def zmp_from_ext_zmp(ext: np.ndarray, kappa: np.ndarray | float, gamma: np.ndarray) -> np.ndarray:
    """Inverse of eq. (9): z = (z_hat + gamma) / kappa."""
    return (np.asarray(ext) + np.asarray(gamma)) / np.asarray(kappa)[..., None]


def lipm_com_acceleration(com: np.ndarray, zmp: np.ndarray, kappa, gamma: np.ndarray, omega_: float) -> np.ndarray:
    """Horizontal CoM acceleration of the LIPM with external forces, eq. (4): omega^2 (c - kappa z + gamma)."""
    return omega_**2 * (np.asarray(com) - np.asarray(kappa)[..., None] * np.asarray(zmp) + np.asarray(gamma))


def dcm(com: np.ndarray, com_vel: np.ndarray, omega_: float) -> np.ndarray:
    """Divergent component of motion, eq. (6): xi = c + dc / omega."""
    return np.asarray(com) + np.asarray(com_vel) / omega_


def dcm_rate(dcm_: np.ndarray, zmp: np.ndarray, kappa, gamma: np.ndarray, omega_: float) -> np.ndarray:
    """DCM dynamics with external forces, eq. (8): dxi = omega (xi - kappa z + gamma)."""
    return omega_ * (np.asarray(dcm_) - np.asarray(kappa)[..., None] * np.asarray(zmp) + np.asarray(gamma))


def wrench_zmp(n_o: np.ndarray, f: np.ndarray, height: float = 0.0) -> np.ndarray:
    """Point of the plane z = ``height`` where the wrench (moment n_O about the origin, force f) has no horizontal
    moment: its CoP / ZMP."""
    return np.array([(-n_o[1] + height * f[0]) / f[2], (n_o[0] + height * f[1]) / f[2]])
