"""Object-driven references for cart pushing. Pure numpy/scipy.

From a cart trajectory (waypoints [t, x, y, yaw] of the cart origin, a C2 cubic spline with zero velocity at both
ends), derive
- footsteps that follow the cart: step k (start t_k, duration T) lands the feet midpoint ``follow_distance`` behind
  the cart origin as the cart will be at t_k + T, feet alternating, checked against the step limits;
- hand pose references: the handle's grasp points carried by the cart;
- the planned hand wrenches: the expected friction mu m g along the cart's forward axis, split over the hands, acting
  on the robot (so pointing backward), ramped in when the cart starts and out when it stops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.interpolate

from lomanip.dynamics import GRAVITY
from lomanip.footsteps import Footstep, FootstepPlan, StepLimits, compose_pose, feet_from_midpoint, smoothstep, wrap_angle
from lomanip.spatial import rotation_rpy, rpy_from_rotation


@dataclass
class CartTrajectory:
    """Cart origin pose (x, y, yaw) through ``waypoints`` (K, 4): t, x, y, yaw [rad]."""

    waypoints: np.ndarray

    def __post_init__(self):
        w = np.asarray(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != 4 or w.shape[0] < 2:
            raise ValueError(f"cart waypoints must be (K >= 2, 4) rows [t, x, y, yaw], got shape {w.shape}")
        if np.any(np.diff(w[:, 0]) <= 0.0):
            raise ValueError("cart waypoint times must increase")
        w = w.copy()
        w[:, 3] = np.unwrap(w[:, 3])
        self.waypoints = w
        self._spline = scipy.interpolate.CubicSpline(w[:, 0], w[:, 1:], bc_type="clamped")

    @property
    def start(self) -> float:
        return float(self.waypoints[0, 0])

    @property
    def end(self) -> float:
        return float(self.waypoints[-1, 0])

    def pose(self, t) -> np.ndarray:
        """(N, 3) poses at times t (held before the first and after the last waypoint)."""
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.start, self.end)
        return self._spline(tt)

    def velocity(self, t) -> np.ndarray:
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        v = self._spline(np.clip(tt, self.start, self.end), 1)
        v[(tt < self.start) | (tt > self.end)] = 0.0
        return v

    def acceleration(self, t) -> np.ndarray:
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        a = self._spline(np.clip(tt, self.start, self.end), 2)
        a[(tt < self.start) | (tt > self.end)] = 0.0
        return a


def follow_midpoint(cart_pose: np.ndarray, distance: float) -> np.ndarray:
    """Feet midpoint pose ``distance`` behind a cart pose (x, y, yaw)."""
    return compose_pose(cart_pose, np.array([-distance, 0.0, 0.0]))


def cart_footsteps(
    traj: CartTrajectory,
    distance: float,
    start_time: float,
    duration: float,
    double_support_ratio: float,
    swing_height: float,
    limits: StepLimits,
    zmp_inward_offset: float,
) -> FootstepPlan:
    """Footsteps following the cart (see the module docstring), then two closing steps bringing the feet side by
    side at the final midpoint."""
    mid0 = follow_midpoint(traj.pose(traj.start)[0], distance)
    left, right = feet_from_midpoint(mid0, limits.nominal_width)
    steps: list[Footstep] = []
    foot = "left"
    t = start_time
    closing = 0
    while closing < 2:
        target_time = t + duration
        if target_time >= traj.end:
            closing += 1
        mid = follow_midpoint(traj.pose(target_time)[0], distance)
        side = limits.nominal_width / 2 if foot == "left" else -limits.nominal_width / 2
        p = compose_pose(mid, np.array([0.0, side, 0.0]))
        steps.append(Footstep(foot, p[0], p[1], float(wrap_angle(p[2])), t, duration, double_support_ratio,
                              swing_height))
        foot = "right" if foot == "left" else "left"
        t += duration
    return FootstepPlan(left, right, steps, limits, zmp_inward_offset)


def cart_hand_poses(traj: CartTrajectory, grasp_points: np.ndarray, grasp_rotations: list[np.ndarray],
                    times: np.ndarray) -> list[np.ndarray]:
    """For each hand, (N, 6) world poses (xyz rpy) of its grasp point on the handle; ``grasp_rotations`` are the
    gripper orientations in the cart frame."""
    poses = traj.pose(times)
    out = []
    for point, R_cg in zip(np.asarray(grasp_points, float), grasp_rotations):
        p = np.zeros((times.size, 6))
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        p[:, 0] = poses[:, 0] + c * point[0] - s * point[1]
        p[:, 1] = poses[:, 1] + s * point[0] + c * point[1]
        p[:, 2] = point[2]
        for k, yaw in enumerate(poses[:, 2]):
            p[k, 3:] = rpy_from_rotation(rotation_rpy((0.0, 0.0, yaw)) @ R_cg)
        out.append(p)
    return out


def friction_ramp(traj: CartTrajectory, ramp: float, times: np.ndarray) -> np.ndarray:
    """0..1: ramps in over ``ramp`` s from the cart's start, out over ``ramp`` s to its stop (cubic)."""
    if ramp <= 0.0:
        return ((times >= traj.start) & (times <= traj.end)).astype(float)
    up, _ = smoothstep((times - traj.start) / ramp)
    down, _ = smoothstep((traj.end - times) / ramp)
    return np.minimum(up, down)


def cart_hand_forces(traj: CartTrajectory, friction: float, cart_mass: float, ramp: float, times: np.ndarray,
                     hands: int = 2) -> np.ndarray:
    """(N, 3) planned force on each hand (acting on the robot): -mu m g / hands along the cart's forward axis."""
    yaw = traj.pose(times)[:, 2]
    mag = friction * cart_mass * GRAVITY / hands * friction_ramp(traj, ramp, times)
    f = np.zeros((times.size, 3))
    f[:, 0] = -mag * np.cos(yaw)
    f[:, 1] = -mag * np.sin(yaw)
    return f


def region_friction(effective: float, other: float) -> float:
    """The coefficient a floor region needs so that Drake's combination 2 m1 m2 / (m1 + m2) with ``other`` (the
    cart pads') gives ``effective``."""
    if not 0.0 < effective < 2.0 * other:
        raise ValueError(f"an effective friction {effective} needs a pad friction above {effective / 2}, got {other}")
    return effective * other / (2.0 * other - effective)


def combined_friction(a: float, b: float) -> float:
    """Drake's combination rule of two friction coefficients."""
    return 2.0 * a * b / (a + b) if a + b > 0.0 else 0.0


def yaw_of_deg(w) -> np.ndarray:
    """Waypoints [t, x, y, yaw_deg] -> [t, x, y, yaw_rad]."""
    a = np.asarray(w, dtype=float).copy()
    a[:, 3] = np.radians(a[:, 3])
    return a
