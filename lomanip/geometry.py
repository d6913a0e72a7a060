"""Support polygons: sole rectangles and contact points in world, convex hulls, points in them. Pure numpy."""

from __future__ import annotations

import math

import numpy as np


def sole_corners(pose6: np.ndarray, half_length: float, half_width: float) -> np.ndarray:
    """Corners (4, 2) of a sole rectangle in world for a sole pose (x, y, z, roll, pitch, yaw)."""
    c, s = math.cos(pose6[5]), math.sin(pose6[5])
    local = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [half_length, half_width]
    return pose6[:2] + local @ np.array([[c, s], [-s, c]])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain) of 2-D points."""
    pts = sorted(map(tuple, np.asarray(points)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def point_in_convex_hull(p: np.ndarray, points: np.ndarray, tol: float = 1e-9) -> bool:
    hull = convex_hull(points)
    edges = np.roll(hull, -1, axis=0) - hull
    rel = np.asarray(p) - hull
    return bool(np.all(edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0] >= -tol))


def footprint(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World xy of the sole contact points (N, 2 in the sole frame) for a sole pose (xyz rpy)."""
    c, s = math.cos(pose[5]), math.sin(pose[5])
    return pose[:2] + points @ np.array([[c, s], [-s, c]])
