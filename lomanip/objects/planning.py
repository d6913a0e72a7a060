"""Planning with objects, pure numpy/scipy: trajectories through waypoints, footsteps that follow an object, the
plan's walking frame, poses of points carried by a moving pose.

A pose row is (x, y, z, roll, pitch, yaw) in world; a planar pose (x, y, yaw).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.interpolate

from lomanip.footsteps import (Footstep, FootstepPlan, FootstepPlanError, StepLimits, compose_pose, feet_from_midpoint,
                               smoothstep, wrap_angle)
from lomanip.spatial import rotation_rpy, rpy_from_rotation


@dataclass
class WaypointTrajectory:
    """Planar pose (x, y, yaw) through ``waypoints`` (K, 4): t, x, y, yaw [rad]; a clamped cubic spline (at rest at
    both ends) through each stretch between rests, held before the first and after the last waypoint. Two
    consecutive waypoints with the same pose are a rest: the object stops at the first and starts again at the
    second; waypoints that are all one pose hold it. The yaw is taken as given, not wrapped: from 0 to 2 pi is a
    full turn."""

    waypoints: np.ndarray

    def __post_init__(self):
        w = np.asarray(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 4 or w.shape[0] < 2:
            raise ValueError(f"waypoints must be (K >= 2, 4) rows [t, x, y, yaw], got shape {w.shape}")
        if np.any(np.diff(w[:, 0]) <= 0.0):
            raise ValueError("waypoint times must increase")
        self.waypoints = w = w.copy()
        rests = [i + 1 for i in range(len(w) - 1) if np.array_equal(w[i, 1:], w[i + 1, 1:])]
        self._stretches = []
        for part in np.split(w, rests):
            if len(part) >= 2:
                spline = scipy.interpolate.CubicSpline(part[:, 0], part[:, 1:], bc_type="clamped")
                self._stretches.append((float(part[0, 0]), float(part[-1, 0]), spline))

    @property
    def start(self) -> float:
        return float(self.waypoints[0, 0])

    @property
    def end(self) -> float:
        return float(self.waypoints[-1, 0])

    def _evaluate(self, t, order: int) -> np.ndarray:
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        # each time in its stretch, or held where the last stretch before it ended (at rest outside the stretches)
        out = np.zeros((tt.size, 3))
        if not self._stretches:  # at rest throughout
            out[:] = self.waypoints[0, 1:] if order == 0 else 0.0
            return out
        for i, (t0, t1, spline) in enumerate(self._stretches):
            later = self._stretches[i + 1][0] if i + 1 < len(self._stretches) else np.inf
            mine = np.flatnonzero((tt >= (t0 if i else -np.inf)) & (tt < later))
            out[mine] = spline(np.clip(tt[mine], t0, t1), order)
            if order:
                out[mine[(tt[mine] < t0) | (tt[mine] > t1)]] = 0.0
        return out

    def pose(self, t) -> np.ndarray:
        """(N, 3) poses at times t."""
        return self._evaluate(t, 0)

    def velocity(self, t) -> np.ndarray:
        return self._evaluate(t, 1)

    def acceleration(self, t) -> np.ndarray:
        return self._evaluate(t, 2)


def yaw_of_deg(w) -> np.ndarray:
    """Waypoints [t, x, y, yaw_deg] -> [t, x, y, yaw_rad], every yaw shifted by the whole turns that bring the first
    into [-pi, pi) (the same poses and turns: 0 -> 720 deg is two turns whatever the start)."""
    a = np.asarray(w, dtype=float).copy()
    a[:, 3] = np.radians(a[:, 3])
    if a.size:
        a[:, 3] -= 2.0 * np.pi * np.floor((a[0, 3] + np.pi) / (2.0 * np.pi))
    return a


def follow_midpoint(pose: np.ndarray, distance: float) -> np.ndarray:
    """Feet midpoint pose ``distance`` behind a planar pose (x, y, yaw)."""
    return compose_pose(pose, np.array([-distance, 0.0, 0.0]))


def follow_footsteps(traj: WaypointTrajectory, distance: float, start_time: float, duration: float,
                     double_support_ratio: float, swing_height: float, limits: StepLimits,
                     zmp_inward_offset: float) -> FootstepPlan:
    """Footsteps that follow an object along ``traj``: step k (start t_k, duration T) lands the feet midpoint
    ``distance`` behind the object as it will be at t_k + T, feet alternating from the left; then two closing steps
    bring the feet side by side at the final midpoint. Checked against the step limits, the yaw between
    consecutive steps unwrapped (sampled once a step, a turn of a whole turn would otherwise look like none)."""
    mid0 = follow_midpoint(traj.pose(traj.start)[0], distance)
    left, right = feet_from_midpoint(mid0, limits.nominal_width)
    steps: list[Footstep] = []
    foot = "left"
    t = start_time
    closing = 0
    previous_yaw = mid0[2]
    while closing < 2:
        target_time = t + duration
        if target_time >= traj.end:
            closing += 1
        mid = follow_midpoint(traj.pose(target_time)[0], distance)
        turn = mid[2] - previous_yaw  # unwrapped: a whole turn in one step is a turn, not none
        if abs(turn) > limits.max_yaw + 1e-9:
            raise FootstepPlanError(
                f"footstep {len(steps)} ({foot}, start {t:.3f} s): the feet would turn {np.degrees(turn):.1f} deg in "
                f"one step, beyond the limit +-{np.degrees(limits.max_yaw):.2f} deg", len(steps), "yaw")
        previous_yaw = mid[2]
        side = limits.nominal_width / 2 if foot == "left" else -limits.nominal_width / 2
        p = compose_pose(mid, np.array([0.0, side, 0.0]))
        steps.append(Footstep(foot, p[0], p[1], float(wrap_angle(p[2])), t, duration, double_support_ratio,
                              swing_height))
        foot = "right" if foot == "left" else "left"
        t += duration
    return FootstepPlan(left, right, steps, limits, zmp_inward_offset)


def ramp_window(start: float, end: float, ramp: float, times: np.ndarray) -> np.ndarray:
    """0..1: ramps in over ``ramp`` s from ``start`` and out over ``ramp`` s to ``end`` (cubic); a step without
    ramp."""
    if ramp <= 0.0:
        return ((times >= start) & (times <= end)).astype(float)
    up, _ = smoothstep((times - start) / ramp)
    down, _ = smoothstep((end - times) / ramp)
    return np.minimum(up, down)


def walking_frame(feet: dict, times: np.ndarray, window: float) -> np.ndarray:
    """(N, 3) planar pose of the plan's feet midpoint frame, smoothed over ``window`` seconds (a centred moving
    average, so that it moves at the walking speed rather than step by step). ``feet``: the plan's sampled sole
    poses by foot (``pose`` (N, 6))."""
    left, right = feet["left"]["pose"], feet["right"]["pose"]
    raw = np.empty((times.size, 3))
    raw[:, :2] = 0.5 * (left[:, :2] + right[:, :2])
    raw[:, 2] = np.unwrap(np.arctan2(np.sin(left[:, 5]) + np.sin(right[:, 5]), np.cos(left[:, 5]) + np.cos(right[:, 5])))
    dt = times[1] - times[0] if times.size > 1 else 1.0
    n = int(round(window / dt))
    if n < 2:
        return raw
    kernel = np.ones(n) / n
    padded = np.pad(raw, ((n // 2, n - 1 - n // 2), (0, 0)), mode="edge")
    return np.stack([np.convolve(padded[:, j], kernel, mode="valid") for j in range(3)], axis=1)


def planar_to_pose(planar: np.ndarray, z: float = 0.0) -> np.ndarray:
    """(N, 3) planar poses -> (N, 6) poses at height ``z``, level."""
    out = np.zeros((planar.shape[0], 6))
    out[:, :2], out[:, 2], out[:, 5] = planar[:, :2], z, planar[:, 2]
    return out


def compose_poses(base: np.ndarray, local_position, local_rotation=None) -> np.ndarray:
    """(N, 6) world poses of a frame fixed in a moving ``base`` (N, 6) at ``local_position`` (3) with
    ``local_rotation`` (3x3, default identity)."""
    p = np.asarray(local_position, float)
    out = np.empty_like(base)
    for k, row in enumerate(base):
        R = rotation_rpy(row[3:])
        out[k, :3] = row[:3] + R @ p
        out[k, 3:] = rpy_from_rotation(R if local_rotation is None else R @ local_rotation)
    return out


def pose_derivatives(pose: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration (N, 3) of the positions of a sampled pose trajectory (central differences)."""
    v = np.gradient(pose[:, :3], dt, axis=0)
    return v, np.gradient(v, dt, axis=0)
