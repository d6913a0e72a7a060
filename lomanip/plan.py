"""The reference plan of a scenario, sampled once on the controller's time grid. Pure numpy.

Everything the ReferenceGenerator outputs is known in advance (footsteps, hand poses, planned hand wrenches), so it is
computed here once, over the whole run plus one preview horizon, and the generator only indexes into these arrays:
the ext-ZMP horizon kappa(t) z_ref(t) - gamma(t) (eq. 9) of every tick is a slice, not a per-tick computation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from lomanip import dynamics
from lomanip.config.plan import HandConfig, WrenchProfileConfig
from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError
from lomanip.footsteps import (FEET, Footstep, FootstepPlan, FootstepPlanError, StepLimits, feet_from_midpoint,
                               step_in_place, walk)
from lomanip.object_plan import CartTrajectory, cart_footsteps, cart_hand_forces, cart_hand_poses
from lomanip.profiles import Level, Sinusoid, WrenchProfile

HANDS = ("left", "right")


def wrench_profile(cfg: WrenchProfileConfig, scale: float = 1.0) -> WrenchProfile:
    """Build a pure WrenchProfile from its config, forces and moments times ``scale``."""
    levels = [
        Level(lv.time, lv.ramp, scale * np.asarray(lv.force, float), scale * np.asarray(lv.moment, float))
        for lv in cfg.levels
    ]
    sinusoids = [
        Sinusoid(sn.start, sn.period, sn.cycles, scale * np.asarray(sn.force, float),
                 scale * np.asarray(sn.moment, float), math.radians(sn.phase_deg))
        for sn in cfg.sinusoids
    ]
    return WrenchProfile(levels=tuple(levels), sinusoids=tuple(sinusoids))


@dataclass
class CartPlan:
    """What the object-driven references need: the cart trajectory, its model and the grippers' orientations in
    the cart frame at the grasp."""

    trajectory: CartTrajectory
    model: object
    grasp_rotations: list


def footstep_plan(cfg: ScenarioConfig, cart: CartPlan | None = None) -> FootstepPlan:
    """The FootstepPlan a scenario's ``plan.footsteps`` describes (following the cart when there is one), with its
    swing-foot shape. A plan the step limits forbid is a ConfigError naming the YAML field that asks for it."""
    fs = cfg.plan.footsteps
    try:
        plan = _footsteps(cfg, cart)
    except FootstepPlanError as e:
        raise ConfigError(f"{_footstep_error_path(cfg, cart, e)}: {e}") from e
    return dataclasses.replace(plan, swing_window=tuple(fs.swing_window), swing_profile=fs.swing_profile)


_STEP_FIELD = {"forward": ".x", "lateral": ".y", "width": ".y", "yaw": ".yaw_deg", "step": ""}
_LIMIT = {"forward": "max_forward", "lateral": "max_lateral", "width": "min_width", "yaw": "max_yaw_deg"}


def _footstep_error_path(cfg: ScenarioConfig, cart: CartPlan | None, e: FootstepPlanError) -> str:
    """The YAML path of what makes footstep ``e.step`` break the limits, and the limit it breaks."""
    fs = cfg.plan.footsteps
    limit = f" (limit plan.footsteps.limits.{_LIMIT[e.quantity]})" if e.quantity in _LIMIT else ""
    if e.step is None:
        return "plan.footsteps.limits"
    if cart is not None:
        # the step lands the feet behind the cart as it will be at the step's end: the waypoint reached then
        step = _footsteps_unchecked(cfg, cart)[e.step]
        times = cart.trajectory.waypoints[:, 0]
        k = int(min(np.searchsorted(times, step.end - 1e-9), len(times) - 1))
        return f"cart.waypoints[{max(k, 1)}]: the cart moves too fast for the feet to follow{limit}"
    if fs.kind == "list":
        return f"plan.footsteps.steps[{e.step}]{_STEP_FIELD[e.quantity]}{limit}"
    if fs.kind == "walk":
        for j in range(len(fs.segments)):  # the first segment whose steps break the limits
            try:
                _footsteps(dataclasses.replace(cfg, plan=dataclasses.replace(
                    cfg.plan, footsteps=dataclasses.replace(fs, segments=fs.segments[: j + 1]))), None)
            except FootstepPlanError:
                return f"plan.footsteps.segments[{j}]{limit}"
    return f"plan.footsteps{limit}"


def _footsteps_unchecked(cfg: ScenarioConfig, cart: CartPlan) -> list[Footstep]:
    """The cart-following steps without the limits (to find which one breaks them)."""
    loose = StepLimits(max_forward=1e9, max_lateral=1e9, max_yaw=1e9, nominal_width=cfg.plan.footsteps.limits.nominal_width,
                       min_width=-1e9)
    fs = cfg.plan.footsteps
    return cart_footsteps(cart.trajectory, cfg.cart.follow_distance, fs.start_time, fs.step_duration,
                          fs.double_support_ratio, fs.swing_height, loose, fs.zmp_inward_offset).steps


def _footsteps(cfg: ScenarioConfig, cart: CartPlan | None) -> FootstepPlan:
    fs = cfg.plan.footsteps
    lim = fs.limits
    limits = StepLimits(
        max_forward=lim.max_forward,
        max_lateral=lim.max_lateral,
        max_yaw=math.radians(lim.max_yaw_deg),
        nominal_width=lim.nominal_width,
        min_width=lim.min_width,
    )
    if cart is not None:
        return cart_footsteps(cart.trajectory, cfg.cart.follow_distance, fs.start_time, fs.step_duration,
                              fs.double_support_ratio, fs.swing_height, limits, fs.zmp_inward_offset)
    mid = np.array([cfg.plan.midpoint[0], cfg.plan.midpoint[1], math.radians(cfg.plan.midpoint[2])])
    common = dict(
        duration=fs.step_duration,
        double_support_ratio=fs.double_support_ratio,
        swing_height=fs.swing_height,
        limits=limits,
        zmp_inward_offset=fs.zmp_inward_offset,
    )
    if fs.kind == "in_place":
        return step_in_place(mid, fs.num_steps, fs.start_time, first_foot=fs.first_foot, **common)
    if fs.kind == "walk":
        segs = [(s[0], s[1], math.radians(s[2])) for s in fs.segments]
        return walk(mid, segs, fs.start_time, **common)
    left, right = feet_from_midpoint(mid, limits.nominal_width)
    steps = []
    if fs.kind == "list":
        for i, st in enumerate(fs.steps):
            steps.append(
                Footstep(
                    st.foot,
                    st.x,
                    st.y,
                    math.radians(st.yaw_deg),
                    fs.start_time + i * fs.step_duration,
                    fs.step_duration,
                    fs.double_support_ratio,
                    fs.swing_height,
                )
            )
    return FootstepPlan(left, right, steps, limits, fs.zmp_inward_offset)


@dataclass
class ReferencePlan:
    """Reference trajectories sampled at ``times = k dt``, k = 0..N-1.

    Arrays: ``zmp`` (N, 2) the foot reference ZMP; ``kappa`` (N,), ``gamma`` (N, 2) from the planned hand wrenches
    (eqs. 3d-3f, ddc_z = 0, ZMP on the floor); ``ext_zmp`` (N, 2) = kappa zmp - gamma (eq. 9); ``feet[foot]`` with
    ``pose`` (N, 6 xyz-rpy of the sole frame), ``velocity`` (N, 6), ``contact`` (N,); ``hands[hand]`` with ``pose``
    (N, 6), ``force`` (N, 3), ``moment`` (N, 3) planned wrench acting on the robot in world, ``contact`` (N,).
    """

    dt: float
    times: np.ndarray
    mass: float
    com_height: float
    omega: float
    footsteps: FootstepPlan
    zmp: np.ndarray
    kappa: np.ndarray
    gamma: np.ndarray
    ext_zmp: np.ndarray
    feet: dict
    hands: dict
    horizon_steps: int

    @property
    def num_samples(self) -> int:
        return int(self.times.size)

    def index(self, t: float) -> int:
        """Tick index of time t (floor to the grid), clipped so that a full horizon is always available."""
        k = int(math.floor(t / self.dt + 1e-6))
        return min(max(k, 0), self.num_samples - 1 - self.horizon_steps)

    @classmethod
    def from_config(
        cls, cfg: ScenarioConfig, mass: float, hand_defaults: dict | None = None, extra_time: float = 1.0,
        cart: CartPlan | None = None,
    ) -> "ReferencePlan":
        """``hand_defaults``: hand -> pose (6) used where a hand's position / rpy is not given (the robot's nominal
        gripper poses); without it such a hand must not be in contact. ``cart``: the object-driven references of
        cart pushing (footsteps following the cart, hands on its handle, wrenches from the expected friction)."""
        dt = cfg.pg.dt
        n_h = int(round(cfg.pg.horizon / dt))
        n = int(math.ceil((cfg.duration + extra_time) / dt)) + n_h + 1
        times = np.arange(n) * dt
        steps = footstep_plan(cfg, cart)
        zmp = steps.sample_zmp(times)
        feet = steps.sample_feet(times)
        if cart is not None:
            poses = cart_hand_poses(cart.trajectory, cart.model.grasp_points, cart.grasp_rotations, times)
            force = cfg.plan.hand_force_scale * cart_hand_forces(
                cart.trajectory, cfg.cart.expected_friction, cart.model.mass, cfg.cart.force_ramp, times, len(HANDS)
            )
            hands = {h: {"pose": poses[i], "force": force, "moment": np.zeros_like(force),
                         "contact": np.ones(times.size, dtype=bool)} for i, h in enumerate(HANDS)}
        else:
            hands = {
                h: hand_trajectory(getattr(cfg.plan, f"{h}_hand"), times, (hand_defaults or {}).get(h), h,
                                   cfg.plan.hand_force_scale)
                for h in HANDS
            }
        positions = np.stack([hands[h]["pose"][:, :3] for h in HANDS], axis=1)
        contact = np.stack([hands[h]["contact"] for h in HANDS], axis=1)[..., None]
        forces = np.stack([hands[h]["force"] for h in HANDS], axis=1) * contact
        moments = np.stack([hands[h]["moment"] for h in HANDS], axis=1) * contact
        kappa, gamma = dynamics.zmp_scale_offset_arrays(mass, positions, forces, moments, zmp_height=0.0, check=False)
        _check_kappa(cfg, times, kappa, contact[:, :, 0], forces, mass, "reference")
        return cls(
            dt=dt,
            times=times,
            mass=mass,
            com_height=cfg.plan.com_height,
            omega=dynamics.omega(cfg.plan.com_height),
            footsteps=steps,
            zmp=zmp,
            kappa=kappa,
            gamma=gamma,
            ext_zmp=dynamics.ext_zmp(zmp, kappa, gamma),
            feet=feet,
            hands=hands,
            horizon_steps=n_h,
        )

    def in_support(self, k: np.ndarray, points: np.ndarray, half_length: float, half_width: float, tol=1e-9):
        """Whether each point (M, 2) at tick k (M,) lies in the support polygon (convex hull of the CoP rectangles of
        the feet in contact at that tick)."""
        k = np.asarray(k)
        pts = np.asarray(points)
        out = np.zeros(k.size, dtype=bool)
        for i, (kk, p) in enumerate(zip(k, pts)):
            corners = [
                sole_corners(self.feet[f]["pose"][kk], half_length, half_width)
                for f in FEET
                if self.feet[f]["contact"][kk]
            ]
            out[i] = point_in_convex_hull(p, np.concatenate(corners), tol)
        return out


def _check_kappa(cfg: ScenarioConfig, times, kappa, contact, forces, mass: float, part: str) -> None:
    """The planned (or applied) hand forces must leave the feet some of the robot's weight: kappa > KAPPA_MIN (3d)."""
    k = int(np.argmin(kappa))
    if kappa[k] > dynamics.KAPPA_MIN:
        return
    hands = [h for i, h in enumerate(HANDS) if contact[k, i] and forces[k, i, 2] > 0.0] or list(HANDS)
    lift = float(forces[k, :, 2].sum())
    raise ConfigError(
        f"{', '.join(f'plan.{h}_hand.{part}' for h in hands)}: at t = {times[k]:.2f} s the hands pull the robot up by "
        f"{lift:.0f} N (times plan.hand_force_scale), {100 * (1 - kappa[k]):.0f} % of its weight m g = "
        f"{mass * dynamics.GRAVITY:.0f} N: the ZMP scale kappa = {kappa[k]:.3f} (eq. 3d) must stay above "
        f"{dynamics.KAPPA_MIN} (the feet must carry some of the weight)")


def check_applied_hand_loads(cfg: ScenarioConfig, plan: "ReferencePlan") -> None:
    """The loads applied in simulation (reference + disturbance) must not lift the robot either."""
    disturbance = [wrench_profile(getattr(cfg.plan, f"{h}_hand").disturbance, cfg.plan.hand_force_scale).evaluate(
        plan.times)[0] for h in HANDS]
    if not any(np.any(d[:, 2] != 0.0) for d in disturbance):
        return
    contact = np.stack([plan.hands[h]["contact"] for h in HANDS], axis=1)
    forces = np.stack([plan.hands[h]["force"] + d for h, d in zip(HANDS, disturbance)], axis=1) * contact[..., None]
    kappa = 1.0 - forces[:, :, 2].sum(axis=1) / (plan.mass * dynamics.GRAVITY)
    _check_kappa(cfg, plan.times, kappa, contact, forces, plan.mass, "disturbance")


def hand_trajectory(h: HandConfig, times: np.ndarray, default_pose=None, name: str = "", scale: float = 1.0) -> dict:
    n = times.size
    pose = np.zeros((n, 6))
    if default_pose is None and h.contact and h.position is None:
        raise ConfigError(f"plan.{name}_hand.position: a hand in contact needs a position (no robot to take it from)")
    default = np.zeros(6) if default_pose is None else np.asarray(default_pose, float)
    pose[:, :3] = default[:3] if h.position is None else h.position
    pose[:, 3:] = default[3:] if h.rpy_deg is None else np.radians(h.rpy_deg)
    force, moment = wrench_profile(h.reference, scale=scale).evaluate(times)
    return {"pose": pose, "force": force, "moment": moment, "contact": np.full(n, bool(h.contact))}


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

