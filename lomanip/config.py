"""Dataclass schemas for everything a scenario YAML file can say, their loading and validation.

Files are loaded with ``pydrake.common.yaml.yaml_load_typed`` (an unknown or ill-typed field is an error), then
``validate`` checks every value against its allowed range and raises ``ConfigError`` naming the field.
Angles in YAML are in degrees (fields ending in ``_deg``); everything else is SI.
"""


import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from lomanip.footsteps import SWING_PROFILES

REPO_ROOT = Path(__file__).resolve().parent.parent
DIAGRAMS_DIR = REPO_ROOT / "diagrams"
MODELS_DIR = REPO_ROOT / "models"


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message names the field."""


def _zeros3() -> list[float]:
    return [0.0, 0.0, 0.0]


# ---------------------------------------------------------------------------------------------------- hand wrenches
@dataclass
class WrenchLevelConfig:
    """Ramp (cubic, over ``ramp`` seconds from ``time``) to a new constant wrench acting on the robot (world frame)."""

    time: float = 0.0
    ramp: float = 1.0
    force: list[float] = field(default_factory=_zeros3)
    moment: list[float] = field(default_factory=_zeros3)


@dataclass
class WrenchSinusoidConfig:
    """amplitude * sin(2 pi (t - start) / period + phase) for ``cycles`` periods from ``start``."""

    start: float = 0.0
    period: float = 1.0
    cycles: float = 1.0
    force: list[float] = field(default_factory=_zeros3)
    moment: list[float] = field(default_factory=_zeros3)
    phase_deg: float = 0.0


@dataclass
class WrenchProfileConfig:
    levels: list[WrenchLevelConfig] = field(default_factory=list)
    sinusoids: list[WrenchSinusoidConfig] = field(default_factory=list)


@dataclass
class HandConfig:
    """A hand holding a fixed world point. ``reference`` is the planned wrench (the PG and the ST's gamma^d know it);
    ``disturbance`` is applied in simulation on top of it and is unknown to the controller."""

    contact: bool = True
    position: Optional[list[float]] = None  # world; None: the gripper's place in the nominal posture
    rpy_deg: Optional[list[float]] = None
    reference: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)
    disturbance: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)


# ---------------------------------------------------------------------------------------------------- footsteps
@dataclass
class StepLimitsConfig:
    max_forward: float = 0.15
    max_lateral: float = 0.10
    max_yaw_deg: float = 12.5
    nominal_width: float = 0.21
    min_width: float = 0.15


@dataclass
class FootstepEntryConfig:
    foot: str = "left"
    x: float = 0.0
    y: float = 0.0
    yaw_deg: float = 0.0


@dataclass
class FootstepsConfig:
    """kind: 'none' (stand), 'in_place' (``num_steps`` steps on the spot), 'walk' (``segments`` of relative midpoint
    motion [dx, dy, dyaw_deg]), 'list' (explicit ``steps``, back to back)."""

    kind: str = "none"
    start_time: float = 1.0
    step_duration: float = 0.8
    double_support_ratio: float = 0.125
    swing_height: float = 0.05
    # fractions of the swing over which the foot moves horizontally, and the profile ('cubic' or 'quintic' minimum
    # jerk); BWC: [0.25, 0.75], cubic, measured worse on the walk (README)
    swing_window: list[float] = field(default_factory=lambda: [0.0, 1.0])
    swing_profile: str = "cubic"
    num_steps: int = 0
    first_foot: str = "left"
    segments: list[list[float]] = field(default_factory=list)
    steps: list[FootstepEntryConfig] = field(default_factory=list)
    zmp_inward_offset: float = 0.02
    limits: StepLimitsConfig = field(default_factory=StepLimitsConfig)


@dataclass
class PlanConfig:
    """``hand_force_scale`` multiplies every hand wrench profile (reference and disturbance): the test cases use forces
    scaled to JVRC-1's weight; 1/0.6 gives the paper's magnitudes."""

    com_height: float = 0.825
    hand_force_scale: float = 1.0
    midpoint: list[float] = field(default_factory=_zeros3)  # initial feet midpoint x, y, yaw_deg
    footsteps: FootstepsConfig = field(default_factory=FootstepsConfig)
    left_hand: HandConfig = field(default_factory=lambda: HandConfig(contact=False))
    right_hand: HandConfig = field(default_factory=lambda: HandConfig(contact=False))


# ---------------------------------------------------------------------------------------------------- cart pushing
@dataclass
class FloorRegionConfig:
    """A rectangle of floor (centre xy, size xy) under the cart with the *effective* cart-floor friction
    coefficient (what the cart feels; the region's own coefficient is derived with Drake's combination rule)."""

    name: str = ""
    center: list[float] = field(default_factory=lambda: [0.0, 0.0])
    size: list[float] = field(default_factory=lambda: [1.0, 1.0])
    friction: float = 0.1


@dataclass
class FrictionChangeConfig:
    """At ``time``, region ``region``'s effective friction becomes ``friction`` (unexpected friction)."""

    time: float = 0.0
    region: str = ""
    friction: float = 0.1


@dataclass
class GraspConfig:
    """The compliant coupling (LinearBushingRollPitchYaw) of each gripper to the handle."""

    force_stiffness: float = 3000.0  # N/m (a stiffer coupling turns millimetres of step bobbing into tens of N)
    force_damping: float = 100.0  # N s/m
    torque_stiffness: float = 50.0  # N m/rad
    torque_damping: float = 1.0  # N m s/rad


@dataclass
class CartConfig:
    """Cart pushing: the cart (models/<model>.yaml) follows ``waypoints`` [t, x, y, yaw_deg] of its origin (a clamped
    cubic spline through the waypoints, at rest at both ends); the feet follow ``follow_distance`` behind it; the planned hand wrenches come from
    ``expected_friction`` mu m g along the motion, split over the hands, ramped over ``force_ramp`` seconds."""

    enabled: bool = False
    model: str = "cart"
    waypoints: list[list[float]] = field(default_factory=list)
    follow_distance: float = 0.65
    expected_friction: float = 0.1
    force_ramp: float = 1.0
    regions: list[FloorRegionConfig] = field(default_factory=list)
    friction_changes: list[FrictionChangeConfig] = field(default_factory=list)
    grasp: GraspConfig = field(default_factory=GraspConfig)


@dataclass
class CartModel:
    """models/cart.yaml."""

    description: str = ""
    mass: float = 10.0
    com: list[float] = field(default_factory=_zeros3)
    box_size: list[float] = field(default_factory=lambda: [0.85, 0.8, 0.65])
    box_center: list[float] = field(default_factory=_zeros3)
    handle_center: list[float] = field(default_factory=_zeros3)
    handle_length: float = 0.8
    handle_radius: float = 0.015
    grasp_points: list[list[float]] = field(default_factory=list)
    pad_points: list[list[float]] = field(default_factory=list)
    pad_radius: float = 0.01
    pad_friction: float = 1.0
    pad_stiffness: float = 1.0e5  # N/m, point-contact stiffness of pads and regions (series-combined: half per pad)
    pad_relaxation_time: float = 0.0  # s, SAP dissipation; larger values make the sliding cart hop


@dataclass
class HandImpedanceConfig:
    """Hand impedance (hand_impedance.py), LocomanipController's values, per axis (angular x y z, linear x y z) in the
    hand frame: M ddp + D dp + K p = K_f (w_measured - w_reference)."""

    enabled: bool = True
    mass: list[float] = field(default_factory=lambda: [2.0, 2.0, 2.0, 10.0, 10.0, 10.0])
    damper: list[float] = field(default_factory=lambda: [200.0, 200.0, 200.0, 1000.0, 1000.0, 1000.0])
    spring: list[float] = field(default_factory=lambda: [200.0, 200.0, 200.0, 1000.0, 1000.0, 1000.0])
    wrench_gain: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
    wrench_filter_period: float = 0.05
    max_offset: float = 0.1  # m and rad


# ---------------------------------------------------------------------------------------------------- controller
@dataclass
class PgConfig:
    """Preview-control PG (section IV). ``kappa``: 'model' (eq. 3d) or 'one' (ablation: ZMP scale ignored);
    ``hand_wrenches``: 'use' or 'ignore' (ablation: the PG plans as if there were no hand wrenches)."""

    dt: float = 0.002
    horizon: float = 2.0
    Q: float = 1.0
    R: float = 1e-8
    kappa: str = "model"
    hand_wrenches: str = "use"


@dataclass
class StConfig:
    """DCM stabilizer (section V). Gains k_p, k_i, k_d are the conventional ones of (24); with
    ``scale_gains_by_kappa`` (eq. 25) the feedback uses k / kappa. Filter "periods" are time constants T of
    y += (dt / T)(x - y), as mc_rtc's cutoff periods. ``force_error_compensation`` false: gamma_bar_L = gamma_bar_H = 0
    (ablation)."""

    k_p: float = 1.25
    k_i: float = 0.0
    k_d: float = 0.0
    scale_gains_by_kappa: bool = True
    zmp_lag_rho: float = 414.0  # identified on the simulated JVRC-1 by scripts/identify_zmp_lag.py (test_zmp_lag.py)
    integral_leak_period: float = 0.0  # 0: pure integral
    integral_limit: float = 0.05  # bound of |int xi_bar' dt| [m s]
    hand_wrench_filter_period: float = 0.05
    gamma_split_period: float = 1.0
    gamma_limit: float = 0.1
    force_error_compensation: bool = True


@dataclass
class WrenchQpConfig:
    """Foot wrench distribution QP (wrench_qp.py): contact wrench cones of the soles (robot.sole_*), costs."""

    friction: float = 0.7
    min_normal_force: float = 15.0
    weight_ankle: float = 100.0
    weight_pressure: float = 1.0
    weight_net_moment: float = 1e4
    # where the ankle-torque cost and the pressure ratio are taken: 'sole' (the sole centres) or 'ankle' (each ankle's
    # projection on its sole, as mc_rtc; JVRC-1's is 3.1 cm behind the sole centre)
    cost_point: str = "sole"


@dataclass
class FootDampingConfig:
    """Foot damping control (foot_damping.py); mc_rtc's laws, our gains (mc_rtc's JVRC-1 0.01 and 1e-4 measure worse
    on test case 1 and stepping in place: README). Ankle (CoP) damping: angular velocity = ``cop_admittance`` x
    (measured - desired sole torque), saturated; foot force difference control in double support: relative vertical
    velocity = ``dfz_admittance`` x force-difference error - ``dfz_damping`` x height difference; ``vdc_frequency``
    pulls the mean height offset back to 0."""

    cop_admittance: float = 0.005  # rad / (N m s)
    max_angular_velocity: float = 0.3  # rad/s
    max_angle: float = 0.2  # rad
    dfz_admittance: float = 5e-4  # m / (N s)
    dfz_damping: float = 0.0  # 1/s
    vdc_frequency: float = 1.0  # 1/s
    max_height_offset: float = 0.04  # m
    wrench_filter_period: float = 0.01  # s, low-pass of the measured foot wrenches
    # s: the ankle corrections relax to 0 with this time constant (Kajita's damping control); 0: pure admittance, as
    # mc_rtc. 0 by default: a leak lets the position servo undo the ST's low-frequency ZMP command (README, test case 3)
    angle_leak_period: float = 0.0
    release_period: float = 0.05  # s: a lifted foot's corrections fade out with this time constant (0: at once)


@dataclass
class IkConfig:
    """Whole-body differential IK (diff_ik.py): task weights, gains [1/s], limits. ``com_mode``: 'track' (the CoM task
    follows the ST's c'^d, dc'^d; the DCM feedback acts through the command ZMP and foot damping, as mc_rtc) or
    'integrate' (it follows the ST's ddc^c integrated on the control robot; measured: falls stepping in place)."""

    com_mode: str = "track"
    weight_com: float = 10000.0
    weight_foot: float = 10000.0
    weight_hand: float = 1000.0
    weight_base: float = 300.0
    weight_torso: float = 300.0
    weight_posture: float = 1.0
    regularization: float = 1e-6
    gain_com: float = 100.0
    gain_foot: float = 200.0
    gain_hand: float = 100.0
    gain_orientation: float = 100.0
    gain_posture: float = 5.0
    max_feedback_speed: float = 0.5  # m/s: cap of a task's position feedback K e
    max_feedback_rate: float = 1.5  # rad/s: cap of a task's orientation feedback
    joint_limit_margin_deg: float = 1.0
    velocity_limit_scale: float = 1.0
    anchor_period: float = 0.1  # s; 0: the control robot is never re-anchored to the measured stance feet
    torque_feedforward: bool = True  # joint servo feed-forward: static torques of the planned contact wrenches
    # the servo's position targets moved along the held velocities between ticks (systems/servo.py): without it the PD
    # torque alternates by Kp v h between plant steps and the F/T samples alias the ripple
    servo_interpolation: bool = True


@dataclass
class BodyLoadConfig:
    """An external wrench on a robot body (world frame, at ``point`` in the body frame), e.g. a push on the pelvis."""

    body: str = "PELVIS_S"
    point: list[float] = field(default_factory=_zeros3)
    profile: WrenchProfileConfig = field(default_factory=WrenchProfileConfig)


@dataclass
class SimConfig:
    """The simulated world: discrete MultibodyPlant, contact, fall detection."""

    time_step: float = 0.001
    contact: str = "point"  # robot soles: 'point' (spheres) or 'hydroelastic' (compliant boxes)
    discrete_contact_approximation: str = "sap"
    floor_friction: float = 1.0
    foot_friction: float = 1.0
    foot_contact_stiffness: float = 0.0  # N/m per sole sphere (point contact); 0: Drake's default
    foot_contact_dissipation: float = 0.0  # s/m, Hunt-Crossley; 0: Drake's default
    fall_tilt_deg: float = 30.0
    fall_height: float = 0.5
    touchdown_window: float = 0.1  # s: a swing foot this close to its planned touchdown and loaded has landed
    touchdown_force: float = 30.0  # N
    loads: list[BodyLoadConfig] = field(default_factory=list)
    log: str = "standard"  # 'standard' or 'full' (adds the stabilizer's and IK's internals)


@dataclass
class RobotConfig:
    """Robot parameters the controller needs. ``mass`` 0 means: from the model."""

    model: str = "jvrc1"  # models/<model>.yaml
    mass: float = 0.0
    sole_half_length: float = 0.10  # CoP region of each sole, about the sole frame (mc_rtc's JVRC-1 values)
    sole_half_width: float = 0.04


@dataclass
class WindowConfig:
    """A time window of a run for the analysis in metrics.json; ``period`` for windows of a periodic disturbance."""

    name: str = ""
    start: float = 0.0
    end: float = 0.0
    period: float = 0.0


@dataclass
class AnalysisConfig:
    """Windows the scenario's metrics are computed over: ``force_phases`` (steady hand force: ZMP deviation, CoM offset,
    lateral sway per phase) and ``disturbance_windows`` (one per period of test case 3's sinusoids)."""

    force_phases: list[WindowConfig] = field(default_factory=list)
    disturbance_windows: list[WindowConfig] = field(default_factory=list)


@dataclass
class ScenarioConfig:
    description: str = ""
    duration: float = 10.0
    robot: RobotConfig = field(default_factory=RobotConfig)
    plan: PlanConfig = field(default_factory=PlanConfig)
    pg: PgConfig = field(default_factory=PgConfig)
    st: StConfig = field(default_factory=StConfig)
    qp: WrenchQpConfig = field(default_factory=WrenchQpConfig)
    damping: FootDampingConfig = field(default_factory=FootDampingConfig)
    ik: IkConfig = field(default_factory=IkConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    analysis: AnalysisConfig = field(default_factory=AnalysisConfig)
    cart: CartConfig = field(default_factory=CartConfig)
    hand_impedance: HandImpedanceConfig = field(default_factory=HandImpedanceConfig)


# ---------------------------------------------------------------------------------------------------- robot model overlay
@dataclass
class FootModel:
    body: str = ""
    sole_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class HandModel:
    body: str = ""
    gripper_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    gripper_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class RobotModel:
    """models/jvrc1.yaml."""

    description: str = ""
    weld_fingers: bool = True
    floating_base: str = "PELVIS_S"
    torso: str = "WAIST_R_S"
    feet: dict[str, FootModel] = field(default_factory=dict)
    sole_contact_points: list[list[float]] = field(default_factory=list)
    sole_sphere_radius: float = 0.01
    sole_box_size: list[float] = field(default_factory=lambda: [0.252, 0.1, 0.02])
    hands: dict[str, HandModel] = field(default_factory=dict)
    pd_gains: dict[str, list[float]] = field(default_factory=dict)
    # actuator effort limits [N m]: each joint's URDF <limit effort>, unless named here ("default": all the others)
    effort_limits: dict[str, float] = field(default_factory=dict)
    nominal_posture_deg: dict[str, float] = field(default_factory=dict)


# ---------------------------------------------------------------------------------------------------- validation
def _require(cond: bool, path: str, allowed: str, value: Any) -> None:
    if not cond:
        raise ConfigError(f"{path}: {allowed}, got {value!r}")


def _vec(path: str, value, n: int = 3) -> None:
    _require(len(value) == n and all(math.isfinite(v) for v in value), path, f"must be {n} finite numbers", value)


def _validate_profile(path: str, p: WrenchProfileConfig) -> None:
    prev = -math.inf
    for i, lv in enumerate(p.levels):
        q = f"{path}.levels[{i}]"
        _require(lv.ramp >= 0.0, f"{q}.ramp", "must be >= 0 s", lv.ramp)
        _require(lv.time >= prev - 1e-12, f"{q}.time", f"must be >= the previous level's end {prev} s", lv.time)
        _vec(f"{q}.force", lv.force)
        _vec(f"{q}.moment", lv.moment)
        prev = lv.time + lv.ramp
    for i, sn in enumerate(p.sinusoids):
        q = f"{path}.sinusoids[{i}]"
        _require(sn.period > 0.0, f"{q}.period", "must be > 0 s", sn.period)
        _require(sn.cycles >= 0.0, f"{q}.cycles", "must be >= 0", sn.cycles)
        _vec(f"{q}.force", sn.force)
        _vec(f"{q}.moment", sn.moment)


def validate(cfg: ScenarioConfig) -> ScenarioConfig:
    """Check every field's range; raise ConfigError naming the first bad field. Returns ``cfg``."""
    _require(cfg.duration > 0.0, "duration", "must be > 0 s", cfg.duration)
    r = cfg.robot
    _require(r.mass >= 0.0, "robot.mass", "must be >= 0 kg (0: from the model)", r.mass)
    _require(r.sole_half_length > 0.0, "robot.sole_half_length", "must be > 0 m", r.sole_half_length)
    _require(r.sole_half_width > 0.0, "robot.sole_half_width", "must be > 0 m", r.sole_half_width)
    p = cfg.plan
    _require(p.com_height > 0.0, "plan.com_height", "must be > 0 m", p.com_height)
    _require(p.hand_force_scale >= 0.0, "plan.hand_force_scale", "must be >= 0", p.hand_force_scale)
    _vec("plan.midpoint", p.midpoint)
    fs = p.footsteps
    kinds = ("none", "in_place", "walk", "list")
    _require(fs.kind in kinds, "plan.footsteps.kind", f"must be one of {kinds}", fs.kind)
    _require(fs.start_time >= 0.0, "plan.footsteps.start_time", "must be >= 0 s", fs.start_time)
    _require(fs.step_duration > 0.0, "plan.footsteps.step_duration", "must be > 0 s", fs.step_duration)
    _require(
        0.0 < fs.double_support_ratio < 1.0,
        "plan.footsteps.double_support_ratio",
        "must be in (0, 1)",
        fs.double_support_ratio,
    )
    _require(0.0 <= fs.swing_height <= 0.3, "plan.footsteps.swing_height", "must be in [0, 0.3] m", fs.swing_height)
    _require(len(fs.swing_window) == 2 and 0.0 <= fs.swing_window[0] < fs.swing_window[1] <= 1.0,
             "plan.footsteps.swing_window", "must be [start, end] with 0 <= start < end <= 1", fs.swing_window)
    _require(fs.swing_profile in SWING_PROFILES, "plan.footsteps.swing_profile",
             f"must be one of {sorted(SWING_PROFILES)}", fs.swing_profile)
    _require(fs.num_steps >= 0, "plan.footsteps.num_steps", "must be >= 0", fs.num_steps)
    _require(fs.first_foot in ("left", "right"), "plan.footsteps.first_foot", "must be 'left' or 'right'", fs.first_foot)
    for i, seg in enumerate(fs.segments):
        _vec(f"plan.footsteps.segments[{i}]", seg)
    for i, st in enumerate(fs.steps):
        _require(st.foot in ("left", "right"), f"plan.footsteps.steps[{i}].foot", "must be 'left' or 'right'", st.foot)
    _require(
        0.0 <= fs.zmp_inward_offset < r.sole_half_width,
        "plan.footsteps.zmp_inward_offset",
        f"must be in [0, robot.sole_half_width = {r.sole_half_width}) m",
        fs.zmp_inward_offset,
    )
    lim = fs.limits
    for name in ("max_forward", "max_lateral", "nominal_width", "min_width", "max_yaw_deg"):
        _require(getattr(lim, name) > 0.0, f"plan.footsteps.limits.{name}", "must be > 0", getattr(lim, name))
    _require(
        lim.min_width <= lim.nominal_width,
        "plan.footsteps.limits.min_width",
        f"must be <= nominal_width = {lim.nominal_width} m",
        lim.min_width,
    )
    for hand in ("left_hand", "right_hand"):
        h: HandConfig = getattr(p, hand)
        if h.position is not None:
            _vec(f"plan.{hand}.position", h.position)
        if h.rpy_deg is not None:
            _vec(f"plan.{hand}.rpy_deg", h.rpy_deg)
        _validate_profile(f"plan.{hand}.reference", h.reference)
        _validate_profile(f"plan.{hand}.disturbance", h.disturbance)
    pg = cfg.pg
    _require(0.0 < pg.dt <= 0.05, "pg.dt", "must be in (0, 0.05] s", pg.dt)
    _require(pg.horizon >= 10 * pg.dt, "pg.horizon", f"must be >= 10 pg.dt = {10 * pg.dt} s", pg.horizon)
    _require(pg.Q > 0.0, "pg.Q", "must be > 0", pg.Q)
    _require(pg.R > 0.0, "pg.R", "must be > 0", pg.R)
    _require(pg.kappa in ("model", "one"), "pg.kappa", "must be 'model' or 'one'", pg.kappa)
    _require(pg.hand_wrenches in ("use", "ignore"), "pg.hand_wrenches", "must be 'use' or 'ignore'", pg.hand_wrenches)
    validate_st(cfg.st)
    for kind in ("force_phases", "disturbance_windows"):
        for i, w in enumerate(getattr(cfg.analysis, kind)):
            q = f"analysis.{kind}[{i}]"
            _require(0.0 <= w.start < w.end, f"{q}", "needs 0 <= start < end (clipped to the run)", (w.start, w.end))
            _require(w.period >= 0.0, f"{q}.period", "must be >= 0 s", w.period)
    validate_cart(cfg.cart)
    validate_impedance(cfg.hand_impedance)
    validate_qp(cfg.qp)
    validate_damping(cfg.damping)
    validate_ik(cfg.ik)
    s = cfg.sim
    _require(0.0 < s.time_step <= cfg.pg.dt, "sim.time_step", f"must be in (0, pg.dt = {cfg.pg.dt}] s", s.time_step)
    ratio = cfg.pg.dt / s.time_step
    _require(abs(ratio - round(ratio)) < 1e-9, "sim.time_step", "must divide pg.dt", s.time_step)
    _require(s.contact in ("point", "hydroelastic"), "sim.contact", "must be 'point' or 'hydroelastic'", s.contact)
    approx = ("sap", "similar", "lagged")
    _require(s.discrete_contact_approximation in approx, "sim.discrete_contact_approximation",
             f"must be one of {approx} (PD actuators need one of them)", s.discrete_contact_approximation)
    for name in ("foot_contact_stiffness", "foot_contact_dissipation", "touchdown_window", "touchdown_force"):
        _require(getattr(s, name) >= 0.0, f"sim.{name}", "must be >= 0 (0: Drake's default)", getattr(s, name))
    for name in ("floor_friction", "foot_friction", "fall_tilt_deg", "fall_height"):
        _require(getattr(s, name) > 0.0, f"sim.{name}", "must be > 0", getattr(s, name))
    _require(s.log in ("standard", "full"), "sim.log", "must be 'standard' or 'full'", s.log)
    for i, load in enumerate(s.loads):
        _vec(f"sim.loads[{i}].point", load.point)
        _validate_profile(f"sim.loads[{i}].profile", load.profile)
    return cfg


def validate_ik(k: IkConfig, prefix: str = "ik") -> None:
    _require(k.com_mode in ("integrate", "track"), f"{prefix}.com_mode", "must be 'integrate' or 'track'", k.com_mode)
    for name in ("weight_com", "weight_foot", "weight_hand", "weight_base", "weight_torso", "weight_posture",
                 "regularization", "gain_com", "gain_foot", "gain_hand", "gain_orientation", "gain_posture",
                 "joint_limit_margin_deg", "anchor_period", "max_feedback_speed", "max_feedback_rate"):
        v = getattr(k, name)
        _require(v >= 0.0 and math.isfinite(v), f"{prefix}.{name}", "must be finite and >= 0", v)
    _require(0.0 < k.velocity_limit_scale <= 1.0, f"{prefix}.velocity_limit_scale", "must be in (0, 1]",
             k.velocity_limit_scale)


def validate_cart(c: CartConfig, prefix: str = "cart") -> None:
    if not c.enabled:
        return
    _require(len(c.waypoints) >= 2, f"{prefix}.waypoints", "needs at least 2 waypoints [t, x, y, yaw_deg]", c.waypoints)
    prev = -math.inf
    for i, w in enumerate(c.waypoints):
        _vec(f"{prefix}.waypoints[{i}]", w, 4)
        _require(w[0] > prev, f"{prefix}.waypoints[{i}]", "times must increase", w[0])
        prev = w[0]
    _require(c.follow_distance > 0.0, f"{prefix}.follow_distance", "must be > 0 m", c.follow_distance)
    _require(0.0 <= c.expected_friction <= 2.0, f"{prefix}.expected_friction", "must be in [0, 2]", c.expected_friction)
    _require(c.force_ramp >= 0.0, f"{prefix}.force_ramp", "must be >= 0 s", c.force_ramp)
    names = set()
    for i, r in enumerate(c.regions):
        q = f"{prefix}.regions[{i}]"
        _vec(f"{q}.center", r.center, 2)
        _vec(f"{q}.size", r.size, 2)
        _require(min(r.size) > 0.0, f"{q}.size", "must be > 0", r.size)
        _require(0.0 < r.friction < 2.0, f"{q}.friction", "must be in (0, 2)", r.friction)
        _require(r.name and r.name not in names, f"{q}.name", "must be a unique non-empty name", r.name)
        names.add(r.name)
    for i, ch in enumerate(c.friction_changes):
        q = f"{prefix}.friction_changes[{i}]"
        _require(ch.region in names, f"{q}.region", f"must name a region of {sorted(names)}", ch.region)
        _require(0.0 < ch.friction < 2.0, f"{q}.friction", "must be in (0, 2)", ch.friction)
        _require(ch.time >= 0.0, f"{q}.time", "must be >= 0 s", ch.time)
    g = c.grasp
    for name in ("force_stiffness", "force_damping", "torque_stiffness", "torque_damping"):
        _require(getattr(g, name) >= 0.0, f"{prefix}.grasp.{name}", "must be >= 0", getattr(g, name))


def validate_impedance(h: HandImpedanceConfig, prefix: str = "hand_impedance") -> None:
    for name in ("mass", "damper", "spring", "wrench_gain"):
        _vec(f"{prefix}.{name}", getattr(h, name), 6)
    _require(min(h.mass) > 0.0, f"{prefix}.mass", "must be > 0", h.mass)
    _require(min(h.damper) >= 0.0 and min(h.spring) > 0.0, f"{prefix}.damper/spring", "damper >= 0, spring > 0",
             (h.damper, h.spring))
    _require(h.wrench_filter_period >= 0.0, f"{prefix}.wrench_filter_period", "must be >= 0 s", h.wrench_filter_period)
    _require(h.max_offset > 0.0, f"{prefix}.max_offset", "must be > 0", h.max_offset)


def validate_qp(q: WrenchQpConfig, prefix: str = "qp") -> None:
    _require(q.friction > 0.0, f"{prefix}.friction", "must be > 0", q.friction)
    _require(q.min_normal_force >= 0.0, f"{prefix}.min_normal_force", "must be >= 0 N", q.min_normal_force)
    for name in ("weight_ankle", "weight_net_moment"):
        _require(getattr(q, name) > 0.0, f"{prefix}.{name}", "must be > 0", getattr(q, name))
    _require(q.weight_pressure >= 0.0, f"{prefix}.weight_pressure", "must be >= 0", q.weight_pressure)
    _require(q.cost_point in ("sole", "ankle"), f"{prefix}.cost_point", "must be 'sole' or 'ankle'", q.cost_point)


def validate_damping(d: FootDampingConfig, prefix: str = "damping") -> None:
    for name in ("cop_admittance", "max_angular_velocity", "max_angle", "dfz_admittance", "dfz_damping",
                 "vdc_frequency", "max_height_offset", "wrench_filter_period", "angle_leak_period", "release_period"):
        v = getattr(d, name)
        _require(v >= 0.0 and math.isfinite(v), f"{prefix}.{name}", "must be finite and >= 0", v)
    _require(d.cop_admittance <= 0.1, f"{prefix}.cop_admittance", "must be in [0, 0.1] rad/(N m s)", d.cop_admittance)
    _require(d.max_angle <= 0.5, f"{prefix}.max_angle", "must be in [0, 0.5] rad", d.max_angle)


def validate_st(st: StConfig, prefix: str = "st") -> None:
    for name in ("k_p", "k_i", "k_d", "integral_leak_period", "hand_wrench_filter_period", "gamma_split_period"):
        v = getattr(st, name)
        _require(v >= 0.0 and math.isfinite(v), f"{prefix}.{name}", "must be finite and >= 0", v)
    _require(st.zmp_lag_rho > 0.0, f"{prefix}.zmp_lag_rho", "must be > 0 rad/s", st.zmp_lag_rho)
    _require(st.integral_limit >= 0.0, f"{prefix}.integral_limit", "must be >= 0 m s", st.integral_limit)
    _require(st.gamma_limit >= 0.0, f"{prefix}.gamma_limit", "must be >= 0 m", st.gamma_limit)


# ---------------------------------------------------------------------------------------------------- loading
def load_scenario(path: str | Path | None = None, data: str | None = None) -> ScenarioConfig:
    """Load and validate a scenario from a YAML file (or a YAML string)."""
    from pydrake.common.yaml import yaml_load_typed

    try:
        if data is not None:
            cfg = yaml_load_typed(schema=ScenarioConfig, data=data)
        else:
            cfg = yaml_load_typed(schema=ScenarioConfig, filename=str(path))
    except (RuntimeError, ValueError) as e:
        where = f"{path}: " if path is not None else ""
        raise ConfigError(f"{where}{e}") from e
    return validate(cfg)


def resolve_scenario_path(name_or_path: str) -> Path:
    """A scenario name (file stem in diagrams/) or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") and p.exists():
        return p
    candidate = DIAGRAMS_DIR / f"{name_or_path}.yaml"
    if candidate.exists():
        return candidate
    names = sorted(f.stem for f in DIAGRAMS_DIR.glob("*.yaml"))
    raise ConfigError(f"unknown scenario {name_or_path!r}: not a YAML file, and not one of {names}")


def dump_scenario(cfg: ScenarioConfig) -> str:
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(cfg)


def asdict(cfg) -> dict:
    return dataclasses.asdict(cfg)


def deg(values) -> np.ndarray:
    return np.radians(np.asarray(values, dtype=float))


def copy_with_midpoint(cfg: ScenarioConfig, cart_plan) -> ScenarioConfig:
    """A copy of ``cfg`` whose initial feet midpoint is the one the cart plan starts from."""
    import copy

    from lomanip.object_plan import follow_midpoint

    out = copy.deepcopy(cfg)
    traj = cart_plan.trajectory
    mid = follow_midpoint(traj.pose(traj.start)[0], cfg.cart.follow_distance)
    out.plan.midpoint = [float(mid[0]), float(mid[1]), math.degrees(mid[2])]
    return out
