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
from lomanip.footsteps import (Footstep, FootstepPlan, FootstepPlanError, StepLimits, feet_from_midpoint, step_in_place,
                               walk)
from lomanip.geometry import point_in_convex_hull, sole_corners
from lomanip.layouts import FEET, HANDS
from lomanip.objects.planning import compose_poses, planar_to_pose, walking_frame
from lomanip.profiles import Level, Sinusoid, WrenchProfile
from lomanip.spatial import rotation_rpy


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
class ObjectPlan:
    """What the reference plan needs of the manipulated object: the object (lomanip.objects) and, for each hand that
    holds it, the gripper's orientation in the object frame at the grasp."""

    obj: object
    grasp_rotations: dict


def footstep_plan(cfg: ScenarioConfig, obj: ObjectPlan | None = None) -> FootstepPlan:
    """The FootstepPlan of the scenario: the object's (one the robot follows) or ``plan.footsteps``, with its
    swing-foot shape. A plan the step limits forbid is a ConfigError naming the YAML field that asks for it."""
    fs = cfg.plan.footsteps
    try:
        plan = _object_footsteps(obj, step_limits(cfg)) or _footsteps(cfg)
    except FootstepPlanError as e:
        raise ConfigError(f"{_footstep_error_path(cfg, obj, e)}: {e}") from e
    return dataclasses.replace(plan, swing_window=tuple(fs.swing_window), swing_profile=fs.swing_profile)


def step_limits(cfg: ScenarioConfig) -> StepLimits:
    lim = cfg.plan.footsteps.limits
    return StepLimits(max_forward=lim.max_forward, max_lateral=lim.max_lateral, max_yaw=math.radians(lim.max_yaw_deg),
                      nominal_width=lim.nominal_width, min_width=lim.min_width)


def _object_footsteps(obj: ObjectPlan | None, limits: StepLimits) -> FootstepPlan | None:
    return obj.obj.footsteps(limits) if obj is not None else None


_STEP_FIELD = {"forward": ".x", "lateral": ".y", "width": ".y", "yaw": ".yaw_deg", "step": ""}
_LIMIT = {"forward": "max_forward", "lateral": "max_lateral", "width": "min_width", "yaw": "max_yaw_deg"}


def _footstep_error_path(cfg: ScenarioConfig, obj: ObjectPlan | None, e: FootstepPlanError) -> str:
    """The YAML path of what makes footstep ``e.step`` break the limits, and the limit it breaks."""
    fs = cfg.plan.footsteps
    limit = f" (limit plan.footsteps.limits.{_LIMIT[e.quantity]})" if e.quantity in _LIMIT else ""
    if e.step is None:
        return "plan.footsteps.limits"
    loose = StepLimits(max_forward=1e9, max_lateral=1e9, max_yaw=1e9, nominal_width=fs.limits.nominal_width,
                       min_width=-1e9)
    following = _object_footsteps(obj, loose)
    if following is not None:
        # the step lands the feet behind the object as it will be at the step's end
        return f"{obj.obj.footstep_error_field(following.steps[e.step].end)}{limit}"
    if fs.kind == "list":
        return f"plan.footsteps.steps[{e.step}]{_STEP_FIELD[e.quantity]}{limit}"
    if fs.kind == "walk":
        for j in range(len(fs.segments)):  # the first segment whose steps break the limits
            try:
                _footsteps(dataclasses.replace(cfg, plan=dataclasses.replace(
                    cfg.plan, footsteps=dataclasses.replace(fs, segments=fs.segments[: j + 1]))))
            except FootstepPlanError:
                return f"plan.footsteps.segments[{j}]{limit}"
    return f"plan.footsteps{limit}"


def _footsteps(cfg: ScenarioConfig) -> FootstepPlan:
    fs = cfg.plan.footsteps
    limits = step_limits(cfg)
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
    (N, 6), ``force`` (N, 3), ``moment`` (N, 3) planned wrench acting on the robot in world, ``contact`` (N,);
    ``object_pose`` (N, 6) the manipulated object's planned pose.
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
    object_pose: np.ndarray | None = None  # (N, 6) the object's planned pose, when there is one

    @property
    def num_samples(self) -> int:
        return int(self.times.size)

    def index(self, t: float) -> int:
        """Tick index of time t (floor to the grid), clipped so that a full horizon is always available."""
        k = int(math.floor(t / self.dt + 1e-6))
        return min(max(k, 0), self.num_samples - 1 - self.horizon_steps)

    @classmethod
    def from_config(
        cls, cfg: ScenarioConfig, hand_defaults: dict | None = None, extra_time: float = 1.0,
        obj: ObjectPlan | None = None,
    ) -> "ReferencePlan":
        """``hand_defaults``: hand -> world pose (6) at t = 0 used where a hand's position / rpy is not given (the
        robot's nominal gripper poses); without it such a hand must not be in contact. ``obj``: the manipulated
        object, which gives the hands that hold it their poses and planned wrenches (and may give the footsteps).
        ``cfg``: a resolved scenario (``lomanip.resolve``: its robot's mass, CoM height, step widths)."""
        if not cfg.robot_layer.name:
            raise ValueError("ReferencePlan.from_config: the scenario is not resolved; plan lomanip.resolve.resolve(cfg)")
        dt, mass = cfg.controller.period, cfg.robot.mass
        n_h = int(round(cfg.pg.horizon / dt))
        n = int(math.ceil((cfg.duration + extra_time) / dt)) + n_h + 1
        times = np.arange(n) * dt
        steps = footstep_plan(cfg, obj)
        zmp = steps.sample_zmp(times)
        feet = steps.sample_feet(times)
        walking = walking_frame(feet, times, cfg.plan.footsteps.step_duration)
        frames = {"midpoint": planar_to_pose(walking)}
        object_pose = None
        if obj is not None:
            object_pose = obj.obj.planned_pose(times, walking)
            frames["object"] = object_pose
        scale = cfg.plan.hand_force_scale
        hands = {}
        for h in HANDS:
            hc = getattr(cfg.plan, f"{h}_hand")
            if obj is not None and h in obj.obj.held_hands:
                hands[h] = held_hand_track(obj, h, hc, times, object_pose, scale)
            else:
                hands[h] = hand_trajectory(hc, times, (hand_defaults or {}).get(h), h, scale, frames)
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
            object_pose=object_pose,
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


def hand_trajectory(h: HandConfig, times: np.ndarray, default_pose=None, name: str = "", scale: float = 1.0,
                    frames: dict | None = None) -> dict:
    """A hand task's pose over time (its ``position`` / ``rpy_deg`` held in its ``frame``, whose sampled world poses
    ``frames`` holds by name) and its planned wrench profile times ``scale``. ``default_pose``: the gripper's world pose
    at t = 0, used for what the task leaves unset."""
    n = times.size
    if default_pose is None and h.contact and h.position is None:
        raise ConfigError(f"plan.{name}_hand.position: a hand in contact needs a position (no robot to take it from)")
    default = np.zeros(6) if default_pose is None else np.asarray(default_pose, float)
    force, moment = wrench_profile(h.reference, scale=scale).evaluate(times)
    out = {"force": force, "moment": moment, "contact": np.full(n, bool(h.contact))}
    if h.frame == "world":
        pose = np.zeros((n, 6))
        pose[:, :3] = default[:3] if h.position is None else h.position
        pose[:, 3:] = default[3:] if h.rpy_deg is None else np.radians(h.rpy_deg)
        out["pose"] = pose
        return out
    if frames is None or h.frame not in frames:
        raise ConfigError(f"plan.{name}_hand.frame: {h.frame!r} needs an object (object.kind)")
    base = frames[h.frame]
    R0 = rotation_rpy(base[0, 3:])
    position = R0.T @ (default[:3] - base[0, :3]) if h.position is None else np.asarray(h.position, float)
    R = R0.T @ rotation_rpy(default[3:]) if h.rpy_deg is None else rotation_rpy(np.radians(h.rpy_deg))
    out["pose"] = compose_poses(base, position, R)
    return out


def held_hand_track(obj: ObjectPlan, hand: str, h: HandConfig, times: np.ndarray, object_pose: np.ndarray,
                    scale: float) -> dict:
    """A hand that holds the object: at its grasp point (gripper orientation as at the grasp), with the object's
    planned wrench on it plus the hand task's own profile, times ``scale``."""
    force, moment = obj.obj.planned_hand_wrenches(times, object_pose)[hand]
    extra_f, extra_m = wrench_profile(h.reference, scale=scale).evaluate(times)
    return {
        "pose": compose_poses(object_pose, obj.obj.grasp_points()[hand], obj.grasp_rotations[hand]),
        "force": scale * force + extra_f,
        "moment": scale * moment + extra_m,
        "contact": np.ones(times.size, dtype=bool),
    }
