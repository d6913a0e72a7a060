"""The controller's sections: ``controller`` (what every block shares: its period), ``pg``, ``st``, ``qp``,
``damping``, ``hand_impedance``, ``ik``. Each block of Fig. 1 takes its own section and validates it with its YAML
path."""


from dataclasses import dataclass

from lomanip.config.schema import Section, choice, mapping, num, require, sections, vector

DT_MIN, DT_MAX = 0.0005, 0.05  # s: the controller periods the blocks are built for


@dataclass
class ControllerConfig(Section):
    """What every block of the controller shares: ``period``, the period of every block's discrete update (the plant
    steps at ``sim.time_step``, which must divide it)."""

    period: float = num(0.002, DT_MIN, DT_MAX, "s")


@dataclass
class PgConfig(Section):
    """Preview-control PG (section IV). ``kappa``: 'model' (eq. 3d) or 'one' (ablation: ZMP scale ignored);
    ``hand_wrenches``: 'use' or 'ignore' (ablation: the PG plans as if there were no hand wrenches). ``horizon``: the
    preview horizon, at least 10 controller periods."""

    horizon: float = num(2.0, 0.0, 10.0, "s", lo_open=True)
    Q: float = num(1.0, 1e-6, 1e6)
    R: float = num(1e-8, 1e-12, 1e3)
    kappa: str = choice("model", ("model", "one"))
    hand_wrenches: str = choice("use", ("use", "ignore"))


@dataclass
class StConfig(Section):
    """DCM stabilizer (section V). Gains k_p, k_i, k_d are the conventional ones of (24); with
    ``scale_gains_by_kappa`` (eq. 25) the feedback uses k / kappa. Filter "periods" are time constants T of
    y += (dt / T)(x - y), as mc_rtc's cutoff periods. ``force_error_compensation`` false: gamma_bar_L = gamma_bar_H = 0
    (ablation)."""

    k_p: float = num(1.25, 0.0, 20.0)
    k_i: float = num(0.0, 0.0, 100.0, "1/s")
    k_d: float = num(0.0, 0.0, 10.0, "s")
    scale_gains_by_kappa: bool = True
    # rho of (15); 0: the robot model's, identified at each controller period (models/<robot>.yaml zmp_lag)
    zmp_lag_rho: float = num(0.0, 0.0, 1.0e4, "rad/s")
    integral_leak_period: float = num(0.0, 0.0, 1000.0, "s")  # 0: pure integral
    integral_limit: float = num(0.05, 0.0, 100.0, "m s")  # bound of |int xi_bar' dt|
    hand_wrench_filter_period: float = num(0.05, 0.0, 10.0, "s")
    gamma_split_period: float = num(1.0, 0.0, 100.0, "s")
    gamma_limit: float = num(0.1, 0.0, 1.0, "m")
    force_error_compensation: bool = True

    def check(self, path: str) -> None:
        require(self.zmp_lag_rho == 0.0 or self.zmp_lag_rho >= 1.0, f"{path}.zmp_lag_rho",
                "must be 0 (the robot model's at controller.period) or in [1, 1e4] rad/s", self.zmp_lag_rho)


@dataclass
class WrenchQpConfig(Section):
    """Foot wrench distribution QP (wrench_qp.py): contact wrench cones of the soles (robot.sole_*), costs."""

    friction: float = num(0.7, 0.0, 5.0, lo_open=True)
    min_normal_force: float = num(15.0, 0.0, 1000.0, "N")
    weight_ankle: float = num(100.0, 0.0, 1.0e8, lo_open=True)
    weight_pressure: float = num(1.0, 0.0, 1.0e8)
    weight_net_moment: float = num(1e4, 0.0, 1.0e10, lo_open=True)
    # where the ankle-torque cost and the pressure ratio are taken: 'sole' (the sole centres) or 'ankle' (each ankle's
    # projection on its sole, as mc_rtc)
    cost_point: str = choice("sole", ("sole", "ankle"))


@dataclass
class FootDampingConfig(Section):
    """Foot damping control (foot_damping.py), mc_rtc's laws. Ankle (CoP) damping: angular velocity =
    ``cop_admittance`` x (measured - desired sole torque), saturated; foot force difference control in double support:
    relative vertical velocity = ``dfz_admittance`` x force-difference error - ``dfz_damping`` x height difference;
    ``vdc_frequency`` pulls the mean height offset back to 0."""

    cop_admittance: float = num(0.005, 0.0, 0.1, "rad/(N m s)")
    max_angular_velocity: float = num(0.3, 0.0, 10.0, "rad/s")
    max_angle: float = num(0.2, 0.0, 0.5, "rad")
    dfz_admittance: float = num(2.5e-4, 0.0, 0.01, "m/(N s)")
    dfz_damping: float = num(0.0, 0.0, 100.0, "1/s")
    vdc_frequency: float = num(1.0, 0.0, 100.0, "1/s")
    max_height_offset: float = num(0.04, 0.0, 0.2, "m")
    wrench_filter_period: float = num(0.01, 0.0, 10.0, "s")  # low-pass of the measured foot wrenches
    # the ankle corrections relax to 0 with this time constant (Kajita's damping control); 0: a pure admittance, as
    # mc_rtc's, so that the position servo does not undo the ST's slow ZMP command
    angle_leak_period: float = num(0.0, 0.0, 1000.0, "s")
    release_period: float = num(0.05, 0.0, 10.0, "s")  # a lifted foot's corrections fade out (0: at once)


@dataclass
class HandImpedanceConfig(Section):
    """Hand impedance (hand_impedance.py), LocomanipController's values, per axis (angular x y z, linear x y z) in the
    hand frame: M ddp + D dp + K p = K_f (w_measured - w_reference)."""

    enabled: bool = True
    mass: list[float] = vector([2.0, 2.0, 2.0, 10.0, 10.0, 10.0], 0.0, 1.0e4, lo_open=True)
    damper: list[float] = vector([200.0, 200.0, 200.0, 1000.0, 1000.0, 1000.0], 0.0, 1.0e6)
    spring: list[float] = vector([200.0, 200.0, 200.0, 1000.0, 1000.0, 1000.0], 0.0, 1.0e6, lo_open=True)
    wrench_gain: list[float] = vector([0.0, 0.0, 0.0, 1.0, 1.0, 1.0], 0.0, 100.0)
    wrench_filter_period: float = num(0.05, 0.0, 10.0, "s")
    max_offset: float = num(0.1, 0.0, 1.0, "m and rad", lo_open=True)


@dataclass
class IkTaskConfig(Section):
    """A task added to the whole-body IK's built-in ones (``ik.tasks``): ``kind`` names a task kind registered with
    ``lomanip.ik.register_task`` (shipped: ``frame_height``, ``frame_position``; lomanip/ik/frame_tasks.py documents
    them), ``name`` how the solver names it ("": the kind), ``frame`` the robot frame it acts on (``base``, ``torso``,
    ``left_sole``, ``right_sole``, ``left_gripper``, ``right_gripper``, whatever the robot's links are called, or a
    body or frame name of its model; "" for a kind that takes none), ``weight`` and ``gain`` as the built-in tasks'
    (the gain a per-second rate, exact over one tick), ``params`` the kind's own numbers, checked by its schema when
    the IK is built."""

    kind: str = ""
    name: str = ""
    frame: str = ""
    weight: float = num(1000.0, 0.0, 1.0e8)
    gain: float = num(100.0, 0.0, 1.0e4, "1/s")
    params: dict[str, float] = mapping(num(0.0, -1.0e6, 1.0e6), max_items=100)


@dataclass
class IkConfig(Section):
    """Whole-body differential IK (lomanip.ik): task weights, gains [1/s], limits. ``com_mode``: 'track' (the CoM task
    follows the ST's c'^d, dc'^d; the DCM feedback acts through the command ZMP and foot damping, as mc_rtc) or
    'integrate' (it follows the ST's ddc^c integrated on the control robot). ``tasks``: tasks added after the
    built-in ones (CoM, soles, grippers, base and torso orientation, posture), in order."""

    com_mode: str = choice("track", ("track", "integrate"))
    weight_com: float = num(10000.0, 0.0, 1.0e8)
    weight_foot: float = num(10000.0, 0.0, 1.0e8)
    weight_hand: float = num(1000.0, 0.0, 1.0e8)
    weight_base: float = num(300.0, 0.0, 1.0e8)
    weight_torso: float = num(300.0, 0.0, 1.0e8)
    weight_posture: float = num(1.0, 0.0, 1.0e8)
    regularization: float = num(1e-6, 0.0, 1.0)
    gain_com: float = num(100.0, 0.0, 1.0e4, "1/s")
    gain_foot: float = num(200.0, 0.0, 1.0e4, "1/s")
    gain_hand: float = num(100.0, 0.0, 1.0e4, "1/s")
    gain_orientation: float = num(100.0, 0.0, 1.0e4, "1/s")
    gain_posture: float = num(5.0, 0.0, 1.0e4, "1/s")
    max_feedback_speed: float = num(0.5, 0.0, 10.0, "m/s")  # cap of a task's position feedback K e
    max_feedback_rate: float = num(1.5, 0.0, 100.0, "rad/s")  # cap of a task's orientation feedback
    joint_limit_margin_deg: float = num(1.0, 0.0, 30.0, "deg")
    velocity_limit_scale: float = num(1.0, 0.0, 1.0, lo_open=True)
    anchor_period: float = num(0.1, 0.0, 1000.0, "s")  # 0: the control robot is never re-anchored to the stance feet
    torque_feedforward: bool = True  # joint servo feed-forward: static torques of the planned contact wrenches
    # the servo's position targets moved along the held velocities between ticks (systems/servo.py): without it the PD
    # torque alternates by Kp v h between plant steps and the F/T samples alias the ripple
    servo_interpolation: bool = True
    tasks: list[IkTaskConfig] = sections(max_items=50)
