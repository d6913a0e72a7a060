"""Footstep plans, the support-phase timeline, the reference ZMP and swing-foot trajectories. Pure numpy.

A foot pose is the pose of the *sole frame* (origin at the sole centre on the floor, x forward along the foot):
(x, y, yaw) on flat ground. A step of foot F to pose P starts at ``start`` and lasts ``duration`` T with
double-support ratio r (as BaselineWalkingController):

    [start, start + rT/2)              double support, ZMP moves from the feet midpoint to the support foot
    [start + rT/2, start + (1-r/2)T)   single support on the other foot, F swings to P, ZMP held on the support foot
    [start + (1-r/2)T, start + T)      double support, ZMP moves to the midpoint of the support foot and P

ZMP waypoints are joined by cubic (zero-velocity) segments. The support-foot ZMP is offset ``zmp_inward_offset`` towards
the other foot. Swing trajectory: the horizontal pose (x, y, yaw) moves from the lift-off pose to the target during the
``swing_window`` fractions (a, b) of the swing, by the ``swing_profile`` ('cubic' 3s^2 - 2s^3, or 'quintic'
10s^3 - 15s^4 + 6s^5: minimum jerk, zero acceleration at both ends), held before and after; the height is a cubic up
to ``swing_height`` at 50 % and back down. Default (0, 1), 'cubic'; BWC's is (0.25, 0.75), 'cubic'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lomanip.layouts import FEET


def wrap_angle(a):
    """Wrap to (-pi, pi]."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def smoothstep(s):
    """Cubic 3s^2 - 2s^3 on [0, 1] (clipped) and its derivative ds."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s)


def minimum_jerk_step(s):
    """Quintic 10s^3 - 15s^4 + 6s^5 on [0, 1] (clipped) and its derivative: zero velocity and acceleration at both
    ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2


SWING_PROFILES = {"cubic": smoothstep, "quintic": minimum_jerk_step}


@dataclass(frozen=True)
class StepLimits:
    """Limits of a step, on the swing foot's landing pose expressed in the support foot's sole frame.

    The swing foot's nominal landing place is beside the support foot at ``nominal_width``; the step may deviate from it
    by ``max_forward`` (along x, either way), ``max_lateral`` outwards and ``max_yaw`` in yaw. Inwards, the feet centres
    must stay ``min_width`` apart: closer means the feet collide or cross.
    """

    max_forward: float = 0.15
    max_lateral: float = 0.10
    max_yaw: float = math.radians(12.5)
    nominal_width: float = 0.21
    min_width: float = 0.15


@dataclass(frozen=True)
class Footstep:
    """Foot ``foot`` ('left' or 'right') lands at sole pose (x, y, yaw)."""

    foot: str
    x: float
    y: float
    yaw: float
    start: float
    duration: float = 0.8
    double_support_ratio: float = 0.125
    swing_height: float = 0.05

    @property
    def swing_start(self) -> float:
        return self.start + 0.5 * self.double_support_ratio * self.duration

    @property
    def swing_end(self) -> float:
        return self.start + (1.0 - 0.5 * self.double_support_ratio) * self.duration

    @property
    def end(self) -> float:
        return self.start + self.duration

    @property
    def pose(self) -> np.ndarray:
        return np.array([self.x, self.y, self.yaw])


@dataclass(frozen=True)
class Phase:
    """A support phase: 'double' or 'single' (then ``swing`` names the swinging foot)."""

    kind: str
    start: float
    end: float
    swing: str | None = None

    @property
    def support(self) -> tuple[str, ...]:
        return tuple(f for f in FEET if f != self.swing)


class FootstepPlanError(ValueError):
    """An invalid footstep plan; the message names the step. ``step``: its index (None: the initial feet);
    ``quantity``: what is out of bounds ('forward', 'lateral', 'yaw', 'width', or 'step' for the step's own
    timing and shape)."""

    def __init__(self, message: str, step: int | None = None, quantity: str = "step"):
        super().__init__(message)
        self.step = step
        self.quantity = quantity


def relative_pose(base: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(x, y, yaw) of ``target`` expressed in the frame of ``base`` (both (x, y, yaw) in world)."""
    c, s = math.cos(base[2]), math.sin(base[2])
    dx, dy = target[0] - base[0], target[1] - base[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(target[2] - base[2]))])


def compose_pose(base: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World (x, y, yaw) of a pose given as ``local`` in the frame of ``base``."""
    c, s = math.cos(base[2]), math.sin(base[2])
    return np.array(
        [base[0] + c * local[0] - s * local[1], base[1] + s * local[0] + c * local[1], base[2] + local[2]]
    )


@dataclass
class FootstepPlan:
    """Initial sole poses and a time-ordered list of steps. Validated on construction."""

    initial_left: np.ndarray
    initial_right: np.ndarray
    steps: list[Footstep] = field(default_factory=list)
    limits: StepLimits = field(default_factory=StepLimits)
    zmp_inward_offset: float = 0.02
    # fractions of the swing over which the foot moves horizontally: the whole swing by default (BWC holds the first
    # and last 25 %, so its foot moves twice as fast in between)
    swing_window: tuple[float, float] = (0.0, 1.0)
    swing_profile: str = "cubic"  # a key of SWING_PROFILES

    def __post_init__(self):
        self.initial_left = np.asarray(self.initial_left, dtype=float).reshape(3)
        self.initial_right = np.asarray(self.initial_right, dtype=float).reshape(3)
        self.validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        a, b = self.swing_window
        if not 0.0 <= a < b <= 1.0:
            raise FootstepPlanError(f"swing_window must satisfy 0 <= start < end <= 1, got ({a}, {b})")
        if self.swing_profile not in SWING_PROFILES:
            raise FootstepPlanError(f"swing_profile must be one of {sorted(SWING_PROFILES)}, got {self.swing_profile!r}")
        feet = {"left": self.initial_left, "right": self.initial_right}
        self._check_pair("initial feet", None, feet["right"], feet["left"], "left", check_limits=False)
        prev_end = -math.inf
        for i, st in enumerate(self.steps):
            name = f"footstep {i} ({st.foot}, start {st.start:.3f} s)"
            if st.foot not in FEET:
                raise FootstepPlanError(f"{name}: foot must be 'left' or 'right', got {st.foot!r}", i)
            if not st.duration > 0.0:
                raise FootstepPlanError(f"{name}: duration must be > 0 s, got {st.duration}", i)
            if not 0.0 < st.double_support_ratio < 1.0:
                raise FootstepPlanError(
                    f"{name}: double_support_ratio must be in (0, 1), got {st.double_support_ratio}", i
                )
            if st.swing_height < 0.0:
                raise FootstepPlanError(f"{name}: swing_height must be >= 0, got {st.swing_height}", i)
            if st.start < prev_end - 1e-9:
                raise FootstepPlanError(
                    f"{name}: starts before the previous step ends ({prev_end:.3f} s); step times must increase", i
                )
            support = "right" if st.foot == "left" else "left"
            self._check_pair(name, i, feet[support], st.pose, st.foot, check_limits=True)
            feet[st.foot] = st.pose
            prev_end = st.end

    def _check_pair(self, name: str, index: int | None, support: np.ndarray, swing: np.ndarray, swing_foot: str,
                    check_limits: bool):
        lim = self.limits
        rel = relative_pose(support, swing)
        lateral = rel[1] if swing_foot == "left" else -rel[1]
        if lateral < lim.min_width - 1e-9:
            raise FootstepPlanError(
                f"{name}: the feet cross or collide: {swing_foot} foot is {lateral:.3f} m to the "
                f"{'left' if swing_foot == 'left' else 'right'} of the other foot, minimum {lim.min_width:.3f} m",
                index, "width",
            )
        if not check_limits:
            return
        if abs(rel[0]) > lim.max_forward + 1e-9:
            raise FootstepPlanError(
                f"{name}: forward step {rel[0]:.3f} m exceeds the limit +-{lim.max_forward:.3f} m", index, "forward"
            )
        if lateral - lim.nominal_width > lim.max_lateral + 1e-9:
            raise FootstepPlanError(
                f"{name}: lateral step {lateral - lim.nominal_width:.3f} m beyond the nominal width exceeds the "
                f"limit {lim.max_lateral:.3f} m", index, "lateral"
            )
        if abs(rel[2]) > lim.max_yaw + 1e-9:
            raise FootstepPlanError(
                f"{name}: yaw step {math.degrees(rel[2]):.2f} deg exceeds the limit "
                f"+-{math.degrees(lim.max_yaw):.2f} deg", index, "yaw"
            )

    # ------------------------------------------------------------------ timeline
    @property
    def end_time(self) -> float:
        return self.steps[-1].end if self.steps else 0.0

    def phases(self, until: float | None = None) -> list[Phase]:
        """Support phases from t = 0 to ``until`` (default: end of the last step)."""
        t_end = self.end_time if until is None else until
        out: list[Phase] = []
        t = 0.0

        def add(kind, t0, t1, swing=None):
            if t1 <= t0 + 1e-12:
                return
            if out and out[-1].kind == kind == "double":
                out[-1] = Phase("double", out[-1].start, t1)
            else:
                out.append(Phase(kind, t0, t1, swing))

        for st in self.steps:
            add("double", t, st.swing_start)
            add("single", st.swing_start, st.swing_end, st.foot)
            t = st.swing_end
        add("double", t, max(t_end, t))
        return out

    def feet_before_step(self) -> list[dict[str, np.ndarray]]:
        """Sole poses of both feet at the start of each step (and one more entry: after the last step)."""
        feet = {"left": self.initial_left.copy(), "right": self.initial_right.copy()}
        out = [dict(feet)]
        for st in self.steps:
            feet[st.foot] = st.pose
            out.append(dict(feet))
        return out

    def support_zmp(self, foot: str, pose: np.ndarray) -> np.ndarray:
        """Reference ZMP on a support foot: the sole centre offset ``zmp_inward_offset`` towards the other foot."""
        inward = -self.zmp_inward_offset if foot == "left" else self.zmp_inward_offset
        return compose_pose(pose, np.array([0.0, inward, 0.0]))[:2]

    def zmp_waypoints(self) -> list[tuple[float, np.ndarray]]:
        """(time, ZMP xy) waypoints; the reference ZMP is the cubic interpolation between consecutive waypoints."""
        feet_seq = self.feet_before_step()
        mid0 = 0.5 * (feet_seq[0]["left"][:2] + feet_seq[0]["right"][:2])
        wps: list[tuple[float, np.ndarray]] = [(0.0, mid0)]
        for i, st in enumerate(self.steps):
            before, after = feet_seq[i], feet_seq[i + 1]
            support = "right" if st.foot == "left" else "left"
            z_support = self.support_zmp(support, before[support])
            wps.append((st.start, 0.5 * (before["left"][:2] + before["right"][:2])))
            wps.append((st.swing_start, z_support))
            wps.append((st.swing_end, z_support))
            wps.append((st.end, 0.5 * (after["left"][:2] + after["right"][:2])))
        return wps

    # ------------------------------------------------------------------ sampling
    def sample_zmp(self, times: np.ndarray) -> np.ndarray:
        """Reference ZMP (N, 2) at ``times`` (sorted)."""
        t = np.asarray(times, dtype=float)
        wps = self.zmp_waypoints()
        wt = np.array([w[0] for w in wps])
        wz = np.array([w[1] for w in wps])
        out = np.empty((t.size, 2))
        out[:] = wz[0]
        for i in range(len(wps) - 1):
            t0, t1 = wt[i], wt[i + 1]
            mask = t >= t0
            if t1 > t0:
                s, _ = smoothstep((t[mask] - t0) / (t1 - t0))
                out[mask] = wz[i] + s[:, None] * (wz[i + 1] - wz[i])
            else:
                out[mask] = wz[i + 1]
        return out

    def sample_feet(self, times: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
        """Sole trajectories of both feet at ``times``: for each foot a dict with
        ``pose`` (N, 6: x, y, z, roll, pitch, yaw), ``velocity`` (N, 6: vx, vy, vz, wx, wy, wz), ``contact`` (N,) bool,
        ``swing_remaining`` (N,) time left in the current swing (0 in contact)."""
        t = np.asarray(times, dtype=float)
        n = t.size
        out = {}
        w0, w1 = self.swing_window
        profile = SWING_PROFILES[self.swing_profile]
        for foot in FEET:
            init = self.initial_left if foot == "left" else self.initial_right
            pose = np.zeros((n, 6))
            vel = np.zeros((n, 6))
            contact = np.ones(n, dtype=bool)
            remaining = np.zeros(n)
            pose[:, 0], pose[:, 1], pose[:, 5] = init[0], init[1], init[2]
            current = init.copy()
            for st in self.steps:
                if st.foot != foot:
                    continue
                target = np.array([st.x, st.y, current[2] + float(wrap_angle(st.yaw - current[2]))])
                ts, te = st.swing_start, st.swing_end
                during = (t >= ts) & (t < te)
                after = t >= te
                if np.any(during):
                    T = te - ts
                    s = (t[during] - ts) / T
                    # horizontal: hold, move over the window (w0, w1) of the swing, hold
                    h, dh = profile((s - w0) / (w1 - w0))
                    dh = dh / ((w1 - w0) * T)
                    delta = target - current
                    pose[during, 0] = current[0] + h * delta[0]
                    pose[during, 1] = current[1] + h * delta[1]
                    pose[during, 5] = current[2] + h * delta[2]
                    vel[during, 0] = dh * delta[0]
                    vel[during, 1] = dh * delta[1]
                    vel[during, 5] = dh * delta[2]
                    # vertical: cubic up to the apex at 50 %, cubic down
                    up = s < 0.5
                    zs, dzs = smoothstep(np.where(up, s / 0.5, (1.0 - s) / 0.5))
                    pose[during, 2] = st.swing_height * zs
                    vel[during, 2] = st.swing_height * dzs / (0.5 * T) * np.where(up, 1.0, -1.0)
                    contact[during] = False
                    remaining[during] = te - t[during]
                pose[after, 0], pose[after, 1], pose[after, 5] = target
                pose[after, 2] = 0.0
                vel[after] = 0.0
                current = target
            pose[:, 5] = wrap_angle(pose[:, 5])
            out[foot] = {"pose": pose, "velocity": vel, "contact": contact, "swing_remaining": remaining}
        return out


# ---------------------------------------------------------------------- plan builders
def feet_from_midpoint(midpoint: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Left and right sole poses beside a feet-midpoint pose (x, y, yaw)."""
    m = np.asarray(midpoint, dtype=float)
    return compose_pose(m, np.array([0.0, width / 2, 0.0])), compose_pose(m, np.array([0.0, -width / 2, 0.0]))


def step_in_place(
    midpoint: np.ndarray,
    num_steps: int,
    start: float,
    duration: float = 0.8,
    double_support_ratio: float = 0.125,
    first_foot: str = "left",
    swing_height: float = 0.05,
    limits: StepLimits = StepLimits(),
    zmp_inward_offset: float = 0.02,
) -> FootstepPlan:
    """``num_steps`` steps on the spot, alternating feet, back to back from ``start``."""
    if num_steps < 0:
        raise FootstepPlanError(f"num_steps must be >= 0, got {num_steps}")
    if first_foot not in FEET:
        raise FootstepPlanError(f"first_foot must be 'left' or 'right', got {first_foot!r}")
    left, right = feet_from_midpoint(midpoint, limits.nominal_width)
    poses = {"left": left, "right": right}
    steps = []
    foot = first_foot
    for i in range(num_steps):
        p = poses[foot]
        steps.append(Footstep(foot, p[0], p[1], p[2], start + i * duration, duration, double_support_ratio, swing_height))
        foot = "right" if foot == "left" else "left"
    return FootstepPlan(left, right, steps, limits, zmp_inward_offset)


def walk(
    midpoint: np.ndarray,
    segments: list[tuple[float, float, float]],
    start: float,
    duration: float = 0.8,
    double_support_ratio: float = 0.125,
    swing_height: float = 0.05,
    limits: StepLimits = StepLimits(),
    zmp_inward_offset: float = 0.02,
) -> FootstepPlan:
    """Walk through ``segments``, each a relative motion (dx, dy, dyaw [rad]) of the feet midpoint expressed in the
    midpoint frame at the segment's start. Each segment is split into the fewest equal steps within ``limits``, led by
    the foot on the side of the motion, and closed by a step bringing the feet side by side."""
    mid = np.asarray(midpoint, dtype=float).copy()
    left, right = feet_from_midpoint(mid, limits.nominal_width)
    steps: list[Footstep] = []
    t = start
    for dx, dy, dyaw in segments:
        goal = compose_pose(mid, np.array([dx, dy, dyaw]))
        n = max(
            1,
            math.ceil(
                max(abs(dx) / limits.max_forward, abs(dy) / limits.max_lateral, abs(dyaw) / limits.max_yaw) - 1e-9
            ),
        )
        lead = "left" if (dy > 1e-9 or (abs(dy) <= 1e-9 and dyaw > 1e-9)) else "right"
        foot = lead
        for i in range(1, n + 2):
            frac = min(i, n) / n
            m_i = np.array([*(mid[:2] + frac * (goal[:2] - mid[:2])), mid[2] + frac * dyaw])
            side = limits.nominal_width / 2 if foot == "left" else -limits.nominal_width / 2
            p = compose_pose(m_i, np.array([0.0, side, 0.0]))
            steps.append(Footstep(foot, p[0], p[1], float(wrap_angle(p[2])), t, duration, double_support_ratio, swing_height))
            t += duration
            foot = "right" if foot == "left" else "left"
        mid = goal
    return FootstepPlan(left, right, steps, limits, zmp_inward_offset)
