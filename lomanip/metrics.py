"""Metrics of a closed-loop run, computed from its log alone (so they can be recomputed from a saved log.npz)."""

from __future__ import annotations

import math

import numpy as np

from lomanip.logs import Log
from lomanip.plan import point_in_convex_hull
from lomanip.spatial import rotation_rpy

FEET = ("left", "right")


def tilt_deg(rpy: np.ndarray) -> np.ndarray:
    """Angle between the body z axis and the world z axis, for rows of (roll, pitch, yaw)."""
    return np.degrees(np.arccos(np.clip(np.cos(rpy[:, 0]) * np.cos(rpy[:, 1]), -1.0, 1.0)))


def rms(x: np.ndarray) -> float:
    x = np.asarray(x)
    if x.size == 0:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(x.reshape(x.shape[0], -1) ** 2, axis=1))))


def footprint(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World xy of the sole contact points (N, 2 in the sole frame) for a sole pose (xyz rpy)."""
    c, s = math.cos(pose[5]), math.sin(pose[5])
    return pose[:2] + points @ np.array([[c, s], [-s, c]])


def zmp_in_support_ratio(log: Log, points: np.ndarray, mask: np.ndarray | None = None,
                         include_loaded: bool = True, loaded: float = 50.0) -> float:
    """Share of ticks where the measured ZMP is inside the support polygon: the hull of the sole footprints (contact
    points) at their planned poses of the feet the plan has in contact, and, with ``include_loaded``, of the feet that
    measurably carry load (> ``loaded`` N: a foot whose lift-off lags the plan by a few ms is still support)."""
    contact = log["ref.contact_phase"] > 0.5
    if include_loaded:
        contact = contact | (log["est.foot_forces"] > loaded)
    zmp = log["est.zmp"]
    idx = np.arange(log.time.size) if mask is None else np.flatnonzero(mask)
    inside = 0
    for k in idx:
        corners = [footprint(log[f"ref.{f}_foot_pose"][k], points) for i, f in enumerate(FEET) if contact[k, i]]
        inside += point_in_convex_hull(zmp[k], np.concatenate(corners), tol=1e-9)
    return inside / max(idx.size, 1)


def foot_slip(log: Log, min_force: float = 50.0) -> float:
    """Largest horizontal drift of a foot during a stance (planned in contact and loaded) from where it was at the
    stance's start [m]."""
    contact = log["ref.contact_phase"] > 0.5
    forces = log["est.foot_forces"]
    worst = 0.0
    for i, f in enumerate(FEET):
        stance = contact[:, i] & (forces[:, i] > min_force)
        xy = log[f"est.{f}_sole_pose"][:, :2]
        start = None
        for k in range(stance.size):
            if stance[k]:
                if start is None:
                    start = xy[k]
                worst = max(worst, float(np.linalg.norm(xy[k] - start)))
            else:
                start = None
    return worst


def closed_loop_metrics(log: Log, info: dict, base_offset: np.ndarray, sole_points: np.ndarray,
                        final_midpoint: np.ndarray) -> dict:
    """The metrics of the humanoid-loop issue. ``base_offset``: the base position relative to the feet midpoint in the
    nominal posture (midpoint frame); ``final_midpoint``: the plan's final feet midpoint (x, y, yaw)."""
    base = log["est.base_pose"]
    settled = log.time >= min(0.5, log.time[-1])
    dcm_err = log["est.dcm"] - log["pg.dcm"]
    com_err = log["est.com"][:, :2] - log["pg.com"][:, :2]
    R = rotation_rpy((0.0, 0.0, final_midpoint[2]))
    planned_base = final_midpoint[:2] + (R @ base_offset)[:2]
    yaw_err = math.degrees(math.atan2(math.sin(base[-1, 5] - final_midpoint[2]), math.cos(base[-1, 5] - final_midpoint[2])))
    wall = info.get("wall_time", float("nan"))
    return {
        "fell": bool(info.get("fell", False)),
        "fall_time": info.get("fall_time"),
        "fall_reason": info.get("fall_reason", ""),
        "max_base_tilt_deg": float(tilt_deg(base[:, 3:]).max()),
        "zmp_in_support_ratio": zmp_in_support_ratio(log, sole_points, settled),
        "zmp_in_planned_support_ratio": zmp_in_support_ratio(log, sole_points, settled, include_loaded=False),
        "dcm_error_rms": rms(dcm_err[settled]),
        "com_error_rms": rms(com_err[settled]),
        "final_base_error_m": float(np.linalg.norm(base[-1, :2] - planned_base)),
        "final_base_yaw_error_deg": abs(yaw_err),
        "foot_slip_m": foot_slip(log),
        "qp_saturated_ratio": float(np.mean(log["qp.saturated"][:, 0] > 0.5)),
        "sim_time": float(info.get("sim_time", log.time[-1])),
        "wall_time": float(wall),
        "realtime_factor": float(info.get("sim_time", log.time[-1]) / wall) if wall and wall > 0 else float("nan"),
    }
