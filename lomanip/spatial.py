"""Small rotation and vector helpers (pure numpy, no per-call allocation beyond the result).

The controller's hot paths use the float kernels (``rpy_entries``, ``angles_of_entries``, ``log_entries``,
``orientation_error_floats``): tuples of Python floats, a fraction of a microsecond per operation where each numpy
call on a 3-vector costs about one. The array functions wrap them."""

from __future__ import annotations

import math

import numpy as np


def rpy_entries(rpy) -> tuple:
    """Rows of R = Rz(yaw) Ry(pitch) Rx(roll) as tuples of floats."""
    r, p, y = rpy
    cr, sr, cp, sp_, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return (
        (cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr),
        (sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr),
        (-sp_, cp * sr, cp * cr),
    )


def rotation_rpy(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.array(rpy_entries(rpy))


def clamp(x, lo, hi) -> np.ndarray:
    """Elementwise min(max(x, lo), hi) (cheaper per call than np.clip's Python wrapper)."""
    return np.minimum(np.maximum(x, lo), hi)


def cross3(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (cheaper per call than the general np.cross)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def cross_floats(a, b) -> tuple:
    """``cross3`` in float arithmetic: a x b of two 3-sequences of floats, as a tuple."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


def skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def angles_of_entries(r00, r10, r20, r21, r22) -> tuple:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll) from the five entries of R the angles need (floats)."""
    return math.atan2(r21, r22), math.atan2(-r20, math.hypot(r00, r10)), math.atan2(r10, r00)


def rpy_from_rotation(R: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    (r00, _, _), (r10, _, _), (r20, r21, r22) = R.tolist()
    return np.array(angles_of_entries(r00, r10, r20, r21, r22))


def quaternion_rows(w: float, x: float, y: float, z: float) -> tuple:
    """Rows of the rotation matrix of the unit quaternion (w, x, y, z), as tuples of floats."""
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
            (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
            (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)))


def rpy_from_quaternion(q) -> np.ndarray:
    """(roll, pitch, yaw) of the rotation of quaternion q = (w, x, y, z) (normalised here), as ``rpy_from_rotation``
    of its matrix."""
    w, x, y, z = np.asarray(q, dtype=float).tolist()
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    (r00, _, _), (r10, _, _), (r20, r21, r22) = quaternion_rows(w * n, x * n, y * n, z * n)
    return np.array(angles_of_entries(r00, r10, r20, r21, r22))


def log_entries(r00, r01, r02, r10, r11, r12, r20, r21, r22) -> tuple:
    """Rotation vector (3 floats) of the rotation matrix with these entries (row-major), in float arithmetic."""
    c = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    angle = math.acos(c)
    vx, vy, vz = r21 - r12, r02 - r20, r10 - r01
    if angle < 1e-6:
        return 0.5 * vx, 0.5 * vy, 0.5 * vz
    if angle > math.pi - 1e-4:  # near pi: the axis from the symmetric part
        ax = math.sqrt(max(0.5 * (r00 + 1.0), 0.0))
        ay = math.sqrt(max(0.5 * (r11 + 1.0), 0.0))
        az = math.sqrt(max(0.5 * (r22 + 1.0), 0.0))
        if ax > 0.0:
            ay = math.copysign(ay, r01 + r10)
            az = math.copysign(az, r02 + r20)
        s = angle / math.sqrt(ax * ax + ay * ay + az * az)
        return s * ax, s * ay, s * az
    s = angle / (2.0 * math.sin(angle))
    return s * vx, s * vy, s * vz


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector w with exp([w]x) = R."""
    return np.array(log_entries(*np.asarray(R, dtype=float).ravel().tolist()))


def orientation_error(rpy, R: np.ndarray) -> np.ndarray:
    """Rotation vector of R_t R^T with R_t = rotation_rpy(rpy): the world-frame rotation taking R to the target
    (what ``rotation_log(rotation_rpy(rpy) @ R.T)`` gives, in float arithmetic without numpy's per-call overhead)."""
    return np.array(orientation_error_floats(rpy, R.tolist()))


def orientation_error_floats(rpy, m) -> tuple:
    """``orientation_error`` of the rotation with rows ``m`` (nested sequences of floats), as 3 floats."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = rpy_entries(rpy)
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = m[0][:3], m[1][:3], m[2][:3]
    return log_entries(a0 * m00 + a1 * m01 + a2 * m02, a0 * m10 + a1 * m11 + a2 * m12, a0 * m20 + a1 * m21 + a2 * m22,
                       b0 * m00 + b1 * m01 + b2 * m02, b0 * m10 + b1 * m11 + b2 * m12, b0 * m20 + b1 * m21 + b2 * m22,
                       c0 * m00 + c1 * m01 + c2 * m02, c0 * m10 + c1 * m11 + c2 * m12, c0 * m20 + c1 * m21 + c2 * m22)


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrix exp([w]x) (Rodrigues: I + sin(a) K + (1 - cos(a)) K^2 with K = [w / a]x, entry by entry in
    float arithmetic)."""
    wx, wy, wz = np.asarray(w, dtype=float).tolist()
    angle = math.sqrt(wx * wx + wy * wy + wz * wz)
    if angle < 1e-12:
        return np.eye(3)
    x, y, z = wx / angle, wy / angle, wz / angle
    s, c = math.sin(angle), math.cos(angle)
    k = 1.0 - c
    return np.array([
        [c + k * x * x, k * x * y - s * z, k * x * z + s * y],
        [k * x * y + s * z, c + k * y * y, k * y * z - s * x],
        [k * x * z - s * y, k * y * z + s * x, c + k * z * z],
    ])
