"""The one place that wires blocks into Drake Diagrams.

``build_planner`` wires the ReferenceGenerator and the PreviewControlPG (the pattern-generation half of Fig. 1) with
loggers at the controller period; ``simulate_planner`` runs it and returns a ``Log``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder

from lomanip import config as cfgmod
from lomanip.logs import Log, versions
from lomanip.plan import ReferencePlan
from lomanip.preview import preview_gains
from lomanip.robot import model_mass
from lomanip.systems.pattern_generator import PreviewControlPG, planned_scale_offset
from lomanip.systems.loads import WrenchLoads, hand_loads
from lomanip.systems.bundle import BundleTaps
from lomanip.systems.logger import TickLogger
from lomanip.systems.reference import ReferenceGenerator


def scenario_mass(cfg: cfgmod.ScenarioConfig) -> float:
    """The mass the controller plans with: ``robot.mass``, or the model's."""
    return cfg.robot.mass if cfg.robot.mass > 0.0 else model_mass()


def make_pg(builder: DiagramBuilder, cfg: cfgmod.ScenarioConfig, plan: ReferencePlan) -> PreviewControlPG:
    """Add the PG fed by the plan's horizon; its initial CoM is on the ext-ZMP it plans for at t = 0."""
    gains = preview_gains(cfg.pg.dt, plan.omega, cfg.pg.horizon, cfg.pg.Q, cfg.pg.R)
    kappa0, gamma0 = planned_scale_offset(plan.kappa[:1], plan.gamma[:1], cfg.pg.kappa, cfg.pg.hand_wrenches)
    c0 = kappa0[0] * plan.zmp[0] - gamma0[0]
    pg = builder.AddNamedSystem("pg", PreviewControlPG(gains, plan.com_height, c0, cfg.pg.kappa, cfg.pg.hand_wrenches))
    return pg


def connect_reference_to_pg(builder: DiagramBuilder, ref: ReferenceGenerator, pg: PreviewControlPG,
                            tap: BundleTaps) -> None:
    for name in ("zmp_ref_horizon", "kappa_horizon", "gamma_horizon"):
        builder.Connect(tap(ref, name), pg.GetInputPort(name))


@dataclass
class Planner:
    diagram: Diagram
    plan: ReferencePlan
    logger: TickLogger


PLANNER_CHANNELS = {
    "ref": (
        "zmp_ref",
        "ext_zmp_ref",
        "kappa",
        "gamma",
        "contact_phase",
        "left_foot_pose",
        "right_foot_pose",
        "left_hand_wrench",
        "right_hand_wrench",
    ),
    "pg": ("com", "com_vel", "com_acc", "dcm", "zmp", "ext_zmp", "kappa", "gamma"),
}


def build_planner(cfg: cfgmod.ScenarioConfig) -> Planner:
    """ReferenceGenerator -> PreviewControlPG, with every output in PLANNER_CHANNELS logged at the PG period."""
    setup = scenario_setup(cfg)
    cfg, plan = setup.cfg, setup.plan
    builder = DiagramBuilder()
    ref = builder.AddNamedSystem("reference", ReferenceGenerator(plan))
    pg = make_pg(builder, cfg, plan)
    tap = BundleTaps(builder)
    connect_reference_to_pg(builder, ref, pg, tap)
    logger = add_tick_logger(builder, {"ref": ref, "pg": pg}, PLANNER_CHANNELS, cfg.pg.dt, tap)
    return Planner(builder.Build(), plan, logger)


def add_tick_logger(builder: DiagramBuilder, systems: dict, channels: dict, period: float,
                    tap: BundleTaps | None = None) -> TickLogger:
    """One TickLogger recording ``channels`` (system key -> port names) of ``systems`` at the controller period.
    The signals reach it through one C++ Multiplexer (and bundle taps: pass the builder's ``tap`` if it has one), so
    a tick costs one Python input Eval."""
    from pydrake.systems.primitives import Multiplexer

    tap = tap or BundleTaps(builder)
    sizes, sources = {}, []
    for key, ports in channels.items():
        for port in ports:
            if f"{key}.{port}" in sizes:  # listed twice: logged once
                continue
            out = tap(systems[key], port)
            sizes[f"{key}.{port}"] = out.size()
            sources.append(out)
    mux = builder.AddNamedSystem("logger_signals", Multiplexer(list(sizes.values())))
    for i, out in enumerate(sources):
        builder.Connect(out, mux.get_input_port(i))
    logger = builder.AddNamedSystem("logger", TickLogger(sizes, period))
    builder.Connect(mux.get_output_port(0), logger.get_input_port())
    return logger


def collect_log(logger: TickLogger, meta: dict, context=None) -> Log:
    """The logger's rows (of the simulation ``context`` belongs to, when given) as a Log."""
    time, channels = logger.data(context)
    return Log(time=time, channels=channels, meta=meta)


def run_meta(cfg: cfgmod.ScenarioConfig, kind: str) -> dict:
    """What a log records besides its channels: the resolved config, versions, the sole CoP region."""
    return {
        "kind": kind,
        "description": cfg.description,
        "config": cfgmod.dump_scenario(cfg),
        "versions": versions(),
        "sole": {"half_length": cfg.robot.sole_half_length, "half_width": cfg.robot.sole_half_width},
    }


def simulate_planner(cfg: cfgmod.ScenarioConfig, duration: float | None = None) -> Log:
    """Run the planning diagram for ``duration`` (default: the scenario's) and return its log."""
    planner = build_planner(cfg)
    sim = Simulator(planner.diagram)
    sim.Initialize()
    # the logger samples at the tick's update, which runs when time moves past the tick: step half a tick more
    sim.AdvanceTo((cfg.duration if duration is None else duration) + 0.5 * cfg.pg.dt)
    return collect_log(planner.logger, run_meta(cfg, "planner"))


@dataclass
class ReducedLoop:
    """The DcmStabilizer closing the loop around a reduced robot (LipmZmpLagPlant)."""

    diagram: Diagram
    plant: object
    stabilizer: object
    logger: TickLogger

    def simulate(self, duration: float) -> Log:
        sim = Simulator(self.diagram)
        sim.Initialize()
        sim.AdvanceTo(duration)
        return collect_log(self.logger, {"kind": "reduced"})


def build_reduced_loop(
    st,
    dt: float,
    mass: float,
    com_height: float,
    rho_plant: float,
    hand_wrenches_fn,
    kappa_desired: float = 1.0,
    gamma_desired=(0.0, 0.0),
    com_desired=(0.0, 0.0),
    zmp_desired=(0.0, 0.0),
    com0=(0.0, 0.0),
    com_vel0=(0.0, 0.0),
    plant_dt: float | None = None,
) -> ReducedLoop:
    """PG stand-in (constant desired signals) -> DcmStabilizer -> LipmZmpLagPlant -> back, with hand wrenches from
    ``hand_wrenches_fn(t)`` acting on the plant and measured by the ST. Logs plant and ST signals every ``dt``."""
    from pydrake.systems.primitives import ConstantVectorSource

    from lomanip.dynamics import omega as lipm_omega
    from lomanip.systems.reduced_models import HandWrenchSource, LipmZmpLagPlant
    from lomanip.systems.stabilizer import DcmStabilizer

    w = lipm_omega(com_height)
    b = DiagramBuilder()
    plant = b.AddNamedSystem(
        "plant", LipmZmpLagPlant(mass, com_height, rho_plant, plant_dt or dt, com0, com_vel0, zmp0=zmp_desired)
    )
    st_sys = b.AddNamedSystem("st", DcmStabilizer(st, dt, mass, w))
    hands = b.AddNamedSystem("hands", HandWrenchSource(hand_wrenches_fn))
    desired = {
        "com_desired": [*com_desired, com_height],
        "com_vel_desired": [0.0, 0.0, 0.0],
        "com_acc_desired": [0.0, 0.0, 0.0],
        "zmp_desired": list(zmp_desired),
        "kappa_desired": [kappa_desired],
        "gamma_desired": list(gamma_desired),
    }
    desired["zmp_command_offset"] = [0.0, 0.0]
    for name, value in desired.items():
        src = b.AddNamedSystem(f"pg_{name}", ConstantVectorSource(value))
        b.Connect(src.get_output_port(), st_sys.GetInputPort(name))
    for name in ("com", "com_vel", "zmp"):
        b.Connect(plant.GetOutputPort(name), st_sys.GetInputPort(name))
    b.Connect(hands.get_output_port(), st_sys.GetInputPort("hand_wrenches"))
    b.Connect(hands.get_output_port(), plant.GetInputPort("hand_wrenches"))
    b.Connect(st_sys.GetOutputPort("zmp_command"), plant.GetInputPort("zmp_command"))
    channels = {
        "plant": ("com", "com_vel", "zmp", "dcm"),
        "st": ("zmp_command", "dcm_error", "com_target", "dcm_target", "gamma_error", "gamma_error_low",
               "gamma_error_high", "gamma_error_high_rate", "net_wrench", "com_acc_command"),
    }
    logger = add_tick_logger(b, {"plant": plant, "st": st_sys}, channels, dt)
    return ReducedLoop(b.Build(), plant, st_sys, logger)


# ==================================================================================================== closed loop
def hand_defaults(robot, midpoint_deg) -> dict:
    """The grippers' world poses (xyz rpy) in the nominal posture with the feet midpoint at ``midpoint_deg``."""
    import math

    from lomanip.robot import HANDS, nominal_configuration
    from lomanip.spatial import rpy_from_rotation

    q = nominal_configuration(robot, (midpoint_deg[0], midpoint_deg[1], math.radians(midpoint_deg[2])))
    ctx = robot.plant.CreateDefaultContext()
    robot.plant.SetPositions(ctx, robot.instance, q)
    out = {}
    for h in HANDS:
        X = robot.gripper_frames[h].CalcPoseInWorld(ctx)
        out[h] = np.concatenate([X.translation(), rpy_from_rotation(X.rotation().matrix())])
    return out


@dataclass
class ScenarioSetup:
    """What the controller knows before its first tick, from the config alone: the control robot, the reference plan
    and the initial configuration (with its hands on the object when there is one)."""

    cfg: cfgmod.ScenarioConfig  # with the initial feet midpoint the object's plan starts from
    model: object  # RobotModel
    ctrl: object  # Jvrc: the controller's kinematic model
    mass: float
    plan: ReferencePlan
    q0: np.ndarray  # initial configuration of the robot
    q_posture: np.ndarray  # the IK's posture target
    cart_plan: object = None  # lomanip.plan.CartPlan when the scenario pushes a cart
    cart_pose0: object = None  # its initial RigidTransform


def scenario_setup(cfg: cfgmod.ScenarioConfig) -> ScenarioSetup:
    """Load the robot, solve the initial posture and plan every reference. Everything that can make a plan
    impossible (step limits, feet that cross, hands lifting the robot, an object schedule too fast, a grasp out of
    reach) raises a ConfigError naming the YAML field here, before any plant is built."""
    import copy
    import math

    from lomanip.plan import check_applied_hand_loads
    from lomanip.robot import control_robot, load_robot_model, nominal_configuration

    model = load_robot_model(cfg.robot.model)
    ctrl = control_robot(model)
    mass = cfg.robot.mass if cfg.robot.mass > 0.0 else ctrl.mass
    cart_plan, q_grasp, cart_pose0 = None, None, None
    if cfg.cart.enabled:
        from lomanip.object_plan import follow_midpoint

        cart_plan, q_grasp, cart_pose0 = grasp_setup(cfg, ctrl)
        traj = cart_plan.trajectory
        mid = follow_midpoint(traj.pose(traj.start)[0], cfg.cart.follow_distance)
        cfg = copy.deepcopy(cfg)
        cfg.plan.midpoint = [float(mid[0]), float(mid[1]), math.degrees(mid[2])]
    mid = (cfg.plan.midpoint[0], cfg.plan.midpoint[1], math.radians(cfg.plan.midpoint[2]))
    q0 = nominal_configuration(ctrl, mid) if q_grasp is None else q_grasp
    plan = ReferencePlan.from_config(cfg, mass, hand_defaults(ctrl, cfg.plan.midpoint), cart=cart_plan)
    check_applied_hand_loads(cfg, plan)
    return ScenarioSetup(cfg, model, ctrl, mass, plan, q0, ctrl.q_nominal if q_grasp is None else q_grasp,
                         cart_plan, cart_pose0)


@dataclass
class ClosedLoop:
    """The whole of Fig. 1 around the simulated JVRC-1."""

    cfg: cfgmod.ScenarioConfig
    diagram: Diagram
    plant: object
    robot: object  # Jvrc in the simulation plant
    control_robot: object  # Jvrc in the controller's kinematic model
    plan: ReferencePlan
    systems: dict
    logger: TickLogger
    cart: object = None  # lomanip.cart.CartHandles when the scenario pushes a cart
    scene_graph: object = None
    cart_plan: object = None

    def simulate(self, duration: float | None = None, progress: bool | str = False,
                 stop=None) -> tuple[Log, dict]:
        """Run until ``duration`` (default: the scenario's), a fall (base tilt > sim.fall_tilt_deg or pelvis below
        sim.fall_height, checked from the first plant step on) or ``stop`` (a ``threading.Event``: set it, e.g. from
        a SIGINT handler, to end the run early with its log so far). ``progress``: False, True (a bar on a terminal,
        status lines otherwise), a ``lomanip.progress.Progress`` mode or a Progress. Returns the log and {"fell", "fall_time",
        "fall_reason", "interrupted", "sim_time", "wall_time"}."""
        import math
        import time as _time

        from pydrake.systems.framework import EventStatus

        from lomanip.progress import Progress

        cfg = self.cfg
        duration = cfg.duration if duration is None else duration
        sim = Simulator(self.diagram)
        root = sim.get_mutable_context()
        plant_ctx = self.plant.GetMyContextFromRoot(root)
        base = self.robot.base_body
        cos_tilt = math.cos(math.radians(cfg.sim.fall_tilt_deg))
        fall = {"fell": False, "fall_time": None, "fall_reason": "", "interrupted": False}
        if isinstance(progress, Progress):
            bar = progress
        else:
            bar = Progress(duration, "lomanip", {True: "auto", False: "off", None: "off"}.get(progress, progress))
        next_check = [0.0]

        def monitor(context):
            t = context.get_time()
            if stop is not None and stop.is_set():
                fall["interrupted"] = True
                return EventStatus.ReachedTermination(None, "interrupted")
            # from the first step on (t = 0 is Initialize: the first tick is logged first), every FALL_CHECK_PERIOD
            if t <= 0.0 or t < next_check[0]:
                return EventStatus.DidNothing()
            next_check[0] = t + FALL_CHECK_PERIOD - 1e-9
            bar.update(t)
            X = self.plant.EvalBodyPoseInWorld(plant_ctx, base)
            z_axis_z = X.rotation().matrix()[2, 2]
            if z_axis_z < cos_tilt or X.translation()[2] < cfg.sim.fall_height:
                fall.update(fell=True, fall_time=t,
                            fall_reason="base tilt" if z_axis_z < cos_tilt else "pelvis height")
                return EventStatus.ReachedTermination(None, "fall")
            return EventStatus.DidNothing()

        sim.set_monitor(monitor)
        sim.Initialize()
        bar.start()
        t0 = _time.perf_counter()
        end = duration + 0.5 * cfg.pg.dt
        for change in sorted(cfg.cart.friction_changes if self.cart is not None else [], key=lambda c: c.time):
            if change.time >= end or fall["fell"] or fall["interrupted"]:
                break
            sim.AdvanceTo(change.time)
            self.set_region_friction(root, change.region, change.friction)
        if not (fall["fell"] or fall["interrupted"]):
            sim.AdvanceTo(end)
        wall = _time.perf_counter() - t0
        t_end = min(root.get_time(), duration)
        outcome = (f"fell at {fall['fall_time']:.2f} s ({fall['fall_reason']})" if fall["fell"] else
                   "interrupted" if fall["interrupted"] else "stood")
        bar.close(t_end, outcome)
        info = dict(fall, sim_time=t_end, wall_time=wall)
        logger_ctx = self.logger.GetMyContextFromRoot(root)
        return collect_log(self.logger, run_meta(cfg, "closed_loop"), logger_ctx), info

    def set_region_friction(self, root_context, region: str, effective: float) -> None:
        """Change a cart floor region's effective friction in a running simulation."""
        from lomanip.cart import set_region_friction

        sg_context = self.scene_graph.GetMyMutableContextFromRoot(root_context)
        set_region_friction(self.scene_graph, sg_context, self.cart, region, effective, self.cart_plan.model)


FALL_CHECK_PERIOD = 0.01  # s

# what every run logs (metrics and figures need these) ...
CLOSED_LOOP_CHANNELS = {
    "ref": ("zmp_ref", "ext_zmp_ref", "kappa", "gamma", "contact_phase", "left_foot_pose", "right_foot_pose",
            "left_hand_wrench", "right_hand_wrench", "left_hand_pose", "right_hand_pose"),
    "pg": ("com", "dcm", "zmp", "ext_zmp", "kappa"),
    "st": ("zmp_command", "dcm_error", "com_target", "gamma_error", "gamma_error_low", "gamma_error_high"),
    "qp": ("saturated",),
    "est": ("com", "dcm", "zmp", "foot_forces", "hand_wrenches", "gamma", "base_pose", "left_sole_pose",
            "right_sole_pose"),
}
# ... and what ``sim.log: full`` adds, for diagnosis
FULL_CHANNELS = {
    "pg": ("com_vel", "com_acc", "gamma"),
    "st": ("dcm_target", "com_acc_command", "net_wrench", "gamma_measured", "kappa_measured", "gamma_error_high_rate"),
    "qp": ("left_foot_wrench_sole", "right_foot_wrench_sole", "left_cop", "right_cop"),
    "est": ("com_vel", "left_cop", "right_cop", "kappa", "left_foot_wrench_sole", "right_foot_wrench_sole"),
    "damping": ("corrections",),
    "ik": ("com_command", "task_errors", "anchor_offset"),
}


def channels_for(cfg: cfgmod.ScenarioConfig) -> dict:
    out = {k: tuple(v) for k, v in CLOSED_LOOP_CHANNELS.items()}
    if cfg.sim.log == "full":
        for k, v in FULL_CHANNELS.items():
            out[k] = out.get(k, ()) + tuple(v)
    return out


def build_closed_loop(cfg: cfgmod.ScenarioConfig, channels: dict | None = None, zmp_offset=None) -> ClosedLoop:
    """Plant (JVRC-1 on a floor) + every block of Fig. 1 (docs/design.md); loggers at the controller period.
    ``zmp_offset``: optional Drake trajectory (2 rows) added to the ST's command ZMP (ZMP-lag identification)."""

    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.primitives import ConstantVectorSource

    from lomanip.dynamics import omega as lipm_omega
    from lomanip.robot import FEET, HANDS, add_floor, add_jvrc, ankles_in_soles
    from lomanip.systems.contact import TouchdownDetector
    from lomanip.systems.diff_ik import DifferentialIK
    from lomanip.systems.estimator import StateEstimator
    from lomanip.systems.foot_damping import FootDampingControl
    from lomanip.systems.sensors import ForceTorqueSensor
    from lomanip.systems.stabilizer import DcmStabilizer
    from lomanip.systems.wrench_qp import WrenchDistributionQP

    setup = scenario_setup(cfg)
    cfg, model, ctrl, mass, plan, q0 = setup.cfg, setup.model, setup.ctrl, setup.mass, setup.plan, setup.q0
    cart_plan, cart_pose0 = setup.cart_plan, setup.cart_pose0
    dt = cfg.pg.dt
    w = lipm_omega(cfg.plan.com_height)
    builder = DiagramBuilder()
    plant_cfg = MultibodyPlantConfig(
        time_step=cfg.sim.time_step,
        discrete_contact_approximation=cfg.sim.discrete_contact_approximation,
        contact_model="point" if cfg.sim.contact == "point" else "hydroelastic_with_fallback",
    )
    plant, scene_graph = AddMultibodyPlant(plant_cfg, builder)
    robot = add_jvrc(plant, model, contact=cfg.sim.contact, friction=cfg.sim.foot_friction,
                     stiffness=cfg.sim.foot_contact_stiffness, dissipation=cfg.sim.foot_contact_dissipation)
    floor_id = add_floor(plant, cfg.sim.floor_friction, hydroelastic=cfg.sim.contact == "hydroelastic")
    cart = None
    if cart_plan is not None:
        from lomanip.cart import add_cart, add_grasp

        cart = add_cart(plant, cart_plan.model, cfg.cart)
        add_grasp(plant, robot, cart, cart_plan.model, cfg.cart.grasp, cart_plan.grasp_rotations)
    plant.Finalize()
    plant.SetDefaultPositions(robot.instance, q0)
    if cart is not None:
        from lomanip.cart import filter_collisions

        filter_collisions(scene_graph, [floor_id], robot.sole_geometry_ids, cart)
        plant.SetDefaultFloatingBaseBodyPose(cart.body, cart_pose0)

    S = {}
    tap = BundleTaps(builder)
    S["ref"] = builder.AddNamedSystem("reference", ReferenceGenerator(plan))
    S["pg"] = make_pg(builder, cfg, plan)
    connect_reference_to_pg(builder, S["ref"], S["pg"], tap)
    S["ft"] = builder.AddNamedSystem(
        "ft_sensors",
        ForceTorqueSensor(plant, {f"{s}_foot": robot.sensor_joints[f"{s}_foot"] for s in FEET}
                          | {f"{s}_hand": robot.sensor_joints[f"{s}_hand"] for s in HANDS}),
    )
    builder.Connect(plant.get_reaction_forces_output_port(), S["ft"].get_input_port())
    S["est"] = builder.AddNamedSystem("estimator", StateEstimator(ctrl, w))
    builder.Connect(plant.get_state_output_port(robot.instance), S["est"].GetInputPort("robot_state"))
    for s in FEET:
        builder.Connect(tap(S["ft"], f"{s}_foot"), S["est"].GetInputPort(f"{s}_foot_ft"))
    for s in HANDS:
        builder.Connect(tap(S["ft"], f"{s}_hand"), S["est"].GetInputPort(f"{s}_hand_ft"))
    S["st"] = builder.AddNamedSystem("stabilizer", DcmStabilizer(cfg.st, dt, mass, w))
    for st_port, pg_port in (("com_desired", "com"), ("com_vel_desired", "com_vel"), ("com_acc_desired", "com_acc"),
                             ("zmp_desired", "zmp"), ("kappa_desired", "kappa"), ("gamma_desired", "gamma")):
        builder.Connect(tap(S["pg"], pg_port), S["st"].GetInputPort(st_port))
    for name in ("com", "com_vel", "zmp", "hand_wrenches"):
        builder.Connect(tap(S["est"], name), S["st"].GetInputPort(name))
    if zmp_offset is None:
        S["zmp_offset"] = builder.AddNamedSystem("zmp_offset", ConstantVectorSource(np.zeros(2)))
    else:
        from pydrake.systems.primitives import TrajectorySource

        S["zmp_offset"] = builder.AddNamedSystem("zmp_offset", TrajectorySource(zmp_offset))
    builder.Connect(S["zmp_offset"].get_output_port(), S["st"].GetInputPort("zmp_command_offset"))
    S["contact"] = builder.AddNamedSystem(
        "touchdown", TouchdownDetector(cfg.sim.touchdown_window, cfg.sim.touchdown_force)
    )
    for name in ("contact_phase", "swing_remaining"):
        builder.Connect(tap(S["ref"], name), S["contact"].GetInputPort(name))
    builder.Connect(tap(S["est"], "foot_forces"), S["contact"].GetInputPort("foot_forces"))
    contact_port = tap(S["contact"], "contact_phase")
    S["qp"] = builder.AddNamedSystem("wrench_qp", WrenchDistributionQP(cfg.qp, cfg.robot, ankles_in_soles(model)))
    builder.Connect(tap(S["st"], "net_wrench"), S["qp"].GetInputPort("net_wrench"))
    builder.Connect(contact_port, S["qp"].GetInputPort("contact_phase"))
    S["damping"] = builder.AddNamedSystem("foot_damping", FootDampingControl(cfg.damping, dt))
    builder.Connect(contact_port, S["damping"].GetInputPort("contact_phase"))
    for s in FEET:
        builder.Connect(tap(S["ref"], f"{s}_foot_pose"), S["qp"].GetInputPort(f"{s}_foot_pose"))
        builder.Connect(tap(S["ref"], f"{s}_foot_pose"), S["damping"].GetInputPort(f"{s}_foot_pose"))
        builder.Connect(tap(S["ref"], f"{s}_foot_velocity"), S["damping"].GetInputPort(f"{s}_foot_velocity"))
        builder.Connect(tap(S["qp"], f"{s}_foot_wrench_sole"),
                        S["damping"].GetInputPort(f"{s}_foot_wrench_desired"))
        builder.Connect(tap(S["est"], f"{s}_foot_wrench_sole"),
                        S["damping"].GetInputPort(f"{s}_foot_wrench_measured"))
    S["ik"] = builder.AddNamedSystem(
        "diff_ik",
        DifferentialIK(ctrl, cfg.ik, dt, q0, setup.q_posture,
                       np.array([*plan.ext_zmp[0], plan.com_height])),
    )
    for name in ("com_target", "com_vel_target", "com_acc_command"):
        builder.Connect(tap(S["st"], name), S["ik"].GetInputPort(name))
    for s in FEET:
        builder.Connect(tap(S["damping"], f"{s}_foot_pose_command"), S["ik"].GetInputPort(f"{s}_foot_pose"))
        builder.Connect(tap(S["damping"], f"{s}_foot_velocity_command"),
                        S["ik"].GetInputPort(f"{s}_foot_velocity"))
    for s in FEET:
        builder.Connect(tap(S["est"], f"{s}_sole_pose"), S["ik"].GetInputPort(f"{s}_sole_measured"))
    builder.Connect(contact_port, S["ik"].GetInputPort("contact_phase"))
    hands_active = [1.0, 1.0] if cart_plan is not None else [float(getattr(cfg.plan, f"{h}_hand").contact) for h in HANDS]
    S["hands_active"] = builder.AddNamedSystem("hands_active", ConstantVectorSource(hands_active))
    builder.Connect(S["hands_active"].get_output_port(), S["ik"].GetInputPort("hands_active"))
    if cfg.hand_impedance.enabled and any(hands_active):
        from lomanip.systems.hand_impedance import HandImpedanceControl

        S["impedance"] = builder.AddNamedSystem("hand_impedance", HandImpedanceControl(cfg.hand_impedance, dt))
        builder.Connect(tap(S["est"], "hand_wrenches"), S["impedance"].GetInputPort("hand_wrenches"))
        builder.Connect(S["hands_active"].get_output_port(), S["impedance"].GetInputPort("hands_active"))
        for s in HANDS:
            builder.Connect(tap(S["ref"], f"{s}_hand_pose"), S["impedance"].GetInputPort(f"{s}_hand_pose"))
            builder.Connect(tap(S["ref"], f"{s}_hand_wrench"), S["impedance"].GetInputPort(f"{s}_hand_wrench"))
            builder.Connect(tap(S["impedance"], f"{s}_hand_pose_command"),
                            S["ik"].GetInputPort(f"{s}_hand_pose"))
    else:
        for s in HANDS:
            builder.Connect(tap(S["ref"], f"{s}_hand_pose"), S["ik"].GetInputPort(f"{s}_hand_pose"))
    if cart is not None:
        from lomanip.systems.object_observer import ObjectObserver

        S["cart"] = builder.AddNamedSystem("cart_observer", ObjectObserver())
        builder.Connect(plant.get_state_output_port(cart.instance), S["cart"].get_input_port())
    if cfg.ik.servo_interpolation:
        from lomanip.systems.servo import ServoTargetInterpolator

        S["servo"] = builder.AddNamedSystem(
            "servo_targets", ServoTargetInterpolator(plant.num_actuated_dofs(robot.instance), dt, cfg.sim.time_step)
        )
        builder.Connect(tap(S["ik"], "desired_state"), S["servo"].get_input_port())
        builder.Connect(S["servo"].get_output_port(), plant.get_desired_state_input_port(robot.instance))
    else:
        builder.Connect(tap(S["ik"], "desired_state"), plant.get_desired_state_input_port(robot.instance))
    for s in FEET:
        builder.Connect(tap(S["qp"], f"{s}_foot_wrench"), S["ik"].GetInputPort(f"{s}_foot_wrench"))
    builder.Connect(tap(S["st"], "hand_wrenches_filtered"), S["ik"].GetInputPort("hand_wrenches"))
    builder.Connect(tap(S["ik"], "feedforward_torque"), plant.get_actuation_input_port(robot.instance))

    sources = []
    loads = body_loads(cfg, plant, robot)
    if loads:
        S["loads"] = builder.AddNamedSystem("loads", WrenchLoads(loads, cfg.sim.time_step, cfg.duration + 1.0))
        sources.append(S["loads"])
    hands = hand_loads(plant, robot, cfg.plan)
    if hands:
        S["hand_load"] = builder.AddNamedSystem("hand_load", WrenchLoads(hands, cfg.sim.time_step, cfg.duration + 1.0))
        sources.append(S["hand_load"])
    if len(sources) == 1:
        builder.Connect(sources[0].get_output_port(), plant.get_applied_spatial_force_input_port())
    elif len(sources) > 1:
        from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer

        mux = builder.AddNamedSystem("applied_forces", ExternallyAppliedSpatialForceMultiplexer(len(sources)))
        for i, src in enumerate(sources):
            builder.Connect(src.get_output_port(), mux.get_input_port(i))
        builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())
    chans = channels or channels_for(cfg)
    if cart is not None and channels is None:
        chans = dict(chans, cart=("pose", "velocity"))
    if "impedance" in S and channels is None:
        chans = dict(chans, impedance=("offsets",))
    logger = add_tick_logger(builder, S, chans, dt, tap)
    diagram = builder.Build()
    return ClosedLoop(cfg, diagram, plant, robot, ctrl, plan, S, logger, cart, scene_graph, cart_plan)


def grasp_setup(cfg: cfgmod.ScenarioConfig, ctrl):
    """Cart pushing at the start: the cart trajectory, the robot's configuration with its grippers on the handle
    (solved with the whole-body IK on the control robot: feet beside each other ``follow_distance`` behind the cart,
    CoM over them, grippers at the grasp points keeping their nominal orientation) and the cart's initial pose."""
    from pydrake.math import RigidTransform, RollPitchYaw

    from lomanip.cart import load_cart_model
    from lomanip.config import IkConfig
    from lomanip.object_plan import CartTrajectory, follow_midpoint, yaw_of_deg
    from lomanip.plan import CartPlan
    from lomanip.robot import FEET, HANDS, nominal_configuration
    from lomanip.spatial import rotation_rpy, rpy_from_rotation
    from lomanip.systems.diff_ik import IkTargets, WholeBodyIK

    model = load_cart_model(cfg.cart.model)
    traj = CartTrajectory(yaw_of_deg(cfg.cart.waypoints))
    c0 = traj.pose(traj.start)[0]
    mid = follow_midpoint(c0, cfg.cart.follow_distance)
    q = nominal_configuration(ctrl, mid)
    ik = WholeBodyIK(ctrl, IkConfig(), cfg.pg.dt, q)
    ik.set_q(q)
    feet = np.zeros((2, 6))
    for i, s in enumerate(FEET):
        p, _ = ik.frame_pose(f"{s}_sole")
        feet[i, :3], feet[i, 5] = p, mid[2]
    R_cart = rotation_rpy((0.0, 0.0, c0[2]))
    hands, rotations = np.zeros((2, 6)), []
    for i, (s, point) in enumerate(zip(HANDS, model.grasp_points)):
        _, R = ik.frame_pose(f"{s}_gripper")
        hands[i, :3] = np.array([c0[0], c0[1], 0.0]) + R_cart @ np.asarray(point, float)
        hands[i, 3:] = rpy_from_rotation(R)
        rotations.append(R_cart.T @ R)
    targets = IkTargets(np.array([mid[0], mid[1], cfg.plan.com_height]), np.zeros(3), feet, np.zeros((2, 6)), hands,
                        np.array([True, True]), mid[2])
    for _ in range(600):
        q, _ = ik.step(q, targets)
    ik.set_q(q)
    for i, s in enumerate(HANDS):
        err = np.linalg.norm(ik.frame_pose(f"{s}_gripper")[0] - hands[i, :3])
        if err > 2e-3:
            raise cfgmod.ConfigError(
                f"cart.follow_distance: the {s} grasp point {hands[i, :3].round(3).tolist()} is out of the {s} "
                f"hand's reach (closest {err:.3f} m) from {cfg.cart.follow_distance:g} m behind the cart; change "
                f"cart.follow_distance or the grasp_points of models/{cfg.cart.model}.yaml"
            )
    X0 = RigidTransform(RollPitchYaw(0.0, 0.0, c0[2]), [c0[0], c0[1], 0.0])
    return CartPlan(traj, model, rotations), q, X0


def body_loads(cfg: cfgmod.ScenarioConfig, plant, robot) -> list:
    """(body, point, profile) of every external load the scenario applies to the robot."""
    from lomanip.plan import wrench_profile

    out = []
    for i, load in enumerate(cfg.sim.loads):
        if not plant.HasBodyNamed(load.body, robot.instance):
            raise cfgmod.ConfigError(f"sim.loads[{i}].body: no body {load.body!r} in the robot")
        out.append((plant.GetBodyByName(load.body, robot.instance), np.asarray(load.point, float),
                    wrench_profile(load.profile)))
    return out


def build_plant_only(cfg: cfgmod.ScenarioConfig, inputs=None) -> tuple[Diagram, object]:
    """The simulation plant of ``build_closed_loop`` (same model, contact and time step) with its PD actuators holding
    the nominal posture from a constant desired state: the cost of the physics alone.

    ``inputs``: (desired_state, actuation) Drake trajectories (e.g. zero-order holds of what a closed loop fed its
    plant) played by C++ ``TrajectorySource``s instead: the physics of that motion without the controller."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource

    from lomanip.robot import add_floor, add_jvrc, load_robot_model, nominal_configuration

    model = load_robot_model(cfg.robot.model)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(
            time_step=cfg.sim.time_step,
            discrete_contact_approximation=cfg.sim.discrete_contact_approximation,
            contact_model="point" if cfg.sim.contact == "point" else "hydroelastic_with_fallback",
        ),
        builder,
    )
    robot = add_jvrc(plant, model, contact=cfg.sim.contact, friction=cfg.sim.foot_friction,
                     stiffness=cfg.sim.foot_contact_stiffness, dissipation=cfg.sim.foot_contact_dissipation)
    add_floor(plant, cfg.sim.floor_friction, hydroelastic=cfg.sim.contact == "hydroelastic")
    plant.Finalize()
    q0 = nominal_configuration(robot)
    plant.SetDefaultPositions(robot.instance, q0)
    qj = np.array([q0[plant.GetJointByName(n, robot.instance).position_start()] for n in robot.joint_names])
    if inputs is None:
        src = builder.AddNamedSystem("hold", ConstantVectorSource(np.concatenate([qj, np.zeros(qj.size)])))
    else:
        src = builder.AddNamedSystem("desired_state", TrajectorySource(inputs[0]))
        tau = builder.AddNamedSystem("actuation", TrajectorySource(inputs[1]))
        builder.Connect(tau.get_output_port(), plant.get_actuation_input_port(robot.instance))
    builder.Connect(src.get_output_port(), plant.get_desired_state_input_port(robot.instance))
    return builder.Build(), plant
