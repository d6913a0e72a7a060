"""The closed loop of Fig. 1 around the simulated robot, built one concern at a time in the figure's order: the world;
pattern generation; the stabilization chain estimator -> ST -> QP -> foot damping -> IK; the hand chain; the loads;
the object's observer; logging."""

from __future__ import annotations

import gc
import math
import time as _time
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource

from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError
from lomanip.diagram.blocks import Blocks, add_logging, collect_log, run_meta
from lomanip.diagram.planner import add_pattern_generation
from lomanip.diagram.setup import ScenarioSetup, scenario_setup
from lomanip.diagram.world import World, add_world
from lomanip.dynamics import omega as lipm_omega
from lomanip.logs import Log
from lomanip.plan import ReferencePlan, wrench_profile
from lomanip.progress import Progress
from lomanip.layouts import FEET, HANDS
from lomanip.robot.plant import ankles_in_soles
from lomanip.systems.contact import TouchdownDetector
from lomanip.systems.diff_ik import DifferentialIK
from lomanip.systems.estimator import StateEstimator
from lomanip.systems.foot_damping import FootDampingControl
from lomanip.systems.hand_impedance import HandImpedanceControl
from lomanip.systems.loads import WrenchLoads
from lomanip.systems.logger import TickLogger
from lomanip.systems.object_observer import ObjectObserver
from lomanip.systems.sensors import ForceTorqueSensor
from lomanip.systems.servo import ServoTargetInterpolator
from lomanip.systems.stabilizer import DcmStabilizer
from lomanip.systems.wrench_qp import WrenchDistributionQP

FALL_CHECK_PERIOD = 0.01  # s


@dataclass
class ClosedLoop:
    """The whole of Fig. 1 around the simulated robot."""

    cfg: ScenarioConfig
    diagram: Diagram
    world: World
    setup: ScenarioSetup
    systems: dict  # block name -> its system
    logger: TickLogger
    faces: dict  # block name -> its named ports (the system, or its ``as_block`` Diagram)

    def signal(self, root_context, block: str, name: str):
        """The value of block ``block``'s signal ``name`` (a named port of its face) in the simulation whose root
        context is ``root_context``."""
        face = self.faces[block]
        return face.GetOutputPort(name).Eval(face.GetMyContextFromRoot(root_context))

    @property
    def plant(self):
        return self.world.plant

    @property
    def robot(self):
        return self.world.robot

    @property
    def control_robot(self):
        return self.setup.ctrl

    @property
    def plan(self) -> ReferencePlan:
        return self.setup.plan

    def simulate(self, duration: float | None = None, progress: bool | str | Progress = False,
                 stop=None) -> tuple[Log, dict]:
        """Run until ``duration`` (default: the scenario's), a fall (base tilt > sim.fall_tilt_deg or the floating base
        below sim.fall_height, checked from the first plant step on) or ``stop`` (a ``threading.Event``: set it, e.g.
        from a SIGINT handler, to end the run early with its log so far). ``progress``: False, True (a bar on a terminal,
        status lines otherwise), a ``lomanip.progress.Progress`` mode or a Progress. Returns the log and {"fell",
        "fall_time", "fall_reason", "interrupted", "sim_time", "wall_time"}."""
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
                            fall_reason="base tilt" if z_axis_z < cos_tilt else "base height")
                return EventStatus.ReachedTermination(None, "fall")
            return EventStatus.DidNothing()

        sim.set_monitor(monitor)
        sim.Initialize()
        bar.start()
        t0 = _time.perf_counter()
        end = duration + 0.5 * cfg.controller.period
        # the controller's per-tick objects are acyclic: the cyclic garbage collector's passes (about 1 % of a run)
        # are put off until the run ends
        gc_was_enabled = gc.isenabled()
        gc.disable()
        try:
            for at, event in sorted(self.world.events, key=lambda e: e[0]):
                if at >= end or fall["fell"] or fall["interrupted"]:
                    break
                sim.AdvanceTo(at)
                event(root)
            if not (fall["fell"] or fall["interrupted"]):
                sim.AdvanceTo(end)
        finally:
            if gc_was_enabled:
                gc.enable()
        wall = _time.perf_counter() - t0
        t_end = min(root.get_time(), duration)
        outcome = (f"fell at {fall['fall_time']:.2f} s ({fall['fall_reason']})" if fall["fell"] else
                   "interrupted" if fall["interrupted"] else "stood")
        bar.close(t_end, outcome)
        info = dict(fall, sim_time=t_end, wall_time=wall)
        logger_ctx = self.logger.GetMyContextFromRoot(root)
        return collect_log(self.logger, run_meta(cfg, "closed_loop", self.world.robot), logger_ctx), info


def build_closed_loop(cfg: ScenarioConfig, zmp_offset=None) -> ClosedLoop:
    """The plant with the robot and the object, and every block of Fig. 1 (docs/design.md), logged at the controller
    period. ``zmp_offset``: optional Drake trajectory (2 rows) added to the ST's command ZMP (ZMP-lag
    identification)."""
    setup = scenario_setup(cfg)
    builder = DiagramBuilder()
    world = add_world(builder, setup)
    blocks = Blocks(builder)
    add_pattern_generation(blocks, setup.cfg, setup.plan)
    add_stabilization(blocks, setup, world, zmp_offset)
    add_hand_chain(blocks, setup)
    add_loads(blocks, setup, world)
    if world.object is not None:
        instance = world.object.instance
        blocks.add("object", ObjectObserver(world.plant.num_positions(instance), world.plant.num_velocities(instance)))
        builder.Connect(world.plant.get_state_output_port(world.object.instance), blocks.inp("object", "state"))
    # the joint torques the plant applied (feed-forward + its PD servos, within the effort limits), per actuator
    actuation = world.plant.get_net_actuation_output_port(world.robot.instance)
    logger = add_logging(blocks, setup.cfg.controller.period, full=setup.cfg.sim.log == "full",
                         ports={"plant.actuation": actuation})
    return ClosedLoop(setup.cfg, builder.Build(), world, setup, blocks.systems, logger, blocks.owners)


def add_stabilization(blocks: Blocks, setup: ScenarioSetup, world: World, zmp_offset=None) -> None:
    """F/T sensors and the estimator (measured CoM, DCM, ZMP, hand wrenches), the DCM stabilizer (section V), the
    touchdown logic, the wrench-distribution QP, foot damping and the whole-body IK, which drives the plant's
    servos (through the target interpolator) with a feed-forward torque."""
    cfg, plan = setup.cfg, setup.plan
    builder, plant, robot = blocks.builder, world.plant, world.robot
    dt, w = cfg.controller.period, lipm_omega(cfg.plan.com_height)
    joints = {f"{s}_foot": robot.sensor_joints[f"{s}_foot"] for s in FEET}
    joints |= {f"{s}_hand": robot.sensor_joints[f"{s}_hand"] for s in HANDS}
    blocks.add("ft", ForceTorqueSensor(plant, joints))
    builder.Connect(plant.get_reaction_forces_output_port(), blocks.inp("ft", "reaction_forces"))
    blocks.add("est", StateEstimator(setup.ctrl, w))
    builder.Connect(plant.get_state_output_port(robot.instance), blocks.inp("est", "robot_state"))
    for s in FEET:
        blocks.connect(("ft", f"{s}_foot"), ("est", f"{s}_foot_ft"))
    for s in HANDS:
        blocks.connect(("ft", f"{s}_hand"), ("est", f"{s}_hand_ft"))

    blocks.add("st", DcmStabilizer(cfg.st, dt, setup.mass, w))
    for st_port, pg_port in (("com_desired", "com"), ("com_vel_desired", "com_vel"), ("com_acc_desired", "com_acc"),
                             ("zmp_desired", "zmp"), ("kappa_desired", "kappa"), ("gamma_desired", "gamma")):
        blocks.connect(("pg", pg_port), ("st", st_port))
    for name in ("com", "com_vel", "zmp", "hand_wrenches"):
        blocks.connect(("est", name), ("st", name))
    offset = ConstantVectorSource(np.zeros(2)) if zmp_offset is None else TrajectorySource(zmp_offset)
    blocks.add("zmp_offset", offset)
    builder.Connect(offset.get_output_port(), blocks.inp("st", "zmp_command_offset"))

    blocks.add("contact", TouchdownDetector(cfg.sim.touchdown_window, cfg.sim.touchdown_force))
    for name in ("contact_phase", "swing_remaining"):
        blocks.connect(("ref", name), ("contact", name))
    blocks.connect(("est", "foot_forces"), ("contact", "foot_forces"))

    blocks.add("qp", WrenchDistributionQP(cfg.qp, cfg.robot, ankles_in_soles(setup.model)))
    blocks.connect(("st", "net_wrench"), ("qp", "net_wrench"))
    blocks.connect(("contact", "contact_phase"), ("qp", "contact_phase"))
    blocks.add("damping", FootDampingControl(cfg.damping, dt))
    blocks.connect(("contact", "contact_phase"), ("damping", "contact_phase"))
    for s in FEET:
        blocks.connect(("ref", f"{s}_foot_pose"), ("qp", f"{s}_foot_pose"))
        blocks.connect(("ref", f"{s}_foot_pose"), ("damping", f"{s}_foot_pose"))
        blocks.connect(("ref", f"{s}_foot_velocity"), ("damping", f"{s}_foot_velocity"))
        blocks.connect(("qp", f"{s}_foot_wrench_sole"), ("damping", f"{s}_foot_wrench_desired"))
        blocks.connect(("est", f"{s}_foot_wrench_sole"), ("damping", f"{s}_foot_wrench_measured"))

    blocks.add("ik", DifferentialIK(setup.ctrl, cfg.ik, dt, setup.q0, setup.q_posture,
                                    np.array([*plan.ext_zmp[0], plan.com_height])))
    for name in ("com_target", "com_vel_target", "com_acc_command"):
        blocks.connect(("st", name), ("ik", name))
    for s in FEET:
        blocks.connect(("damping", f"{s}_foot_pose_command"), ("ik", f"{s}_foot_pose"))
        blocks.connect(("damping", f"{s}_foot_velocity_command"), ("ik", f"{s}_foot_velocity"))
        blocks.connect(("est", f"{s}_sole_pose"), ("ik", f"{s}_sole_measured"))
        blocks.connect(("qp", f"{s}_foot_wrench"), ("ik", f"{s}_foot_wrench"))
    blocks.connect(("contact", "contact_phase"), ("ik", "contact_phase"))
    blocks.connect(("st", "hand_wrenches_filtered"), ("ik", "hand_wrenches"))
    builder.Connect(blocks.out("ik", "feedforward_torque"), plant.get_actuation_input_port(robot.instance))
    if cfg.ik.servo_interpolation:
        blocks.add("servo", ServoTargetInterpolator(plant.num_actuated_dofs(robot.instance), dt, cfg.sim.time_step))
        blocks.connect(("ik", "desired_state"), ("servo", "desired_state"))
        builder.Connect(blocks.out("servo", "desired_state"), plant.get_desired_state_input_port(robot.instance))
    else:
        builder.Connect(blocks.out("ik", "desired_state"), plant.get_desired_state_input_port(robot.instance))


def add_hand_chain(blocks: Blocks, setup: ScenarioSetup) -> None:
    """Which hands have a task, and the hand impedance between their references and the IK (or the references
    straight to the IK when it is off or no hand has a task)."""
    active = setup.active_hands
    blocks.add("hands_active", ConstantVectorSource(active))
    blocks.connect(("hands_active", "y0"), ("ik", "hands_active"))
    if setup.cfg.hand_impedance.enabled and any(active):
        blocks.add("impedance", HandImpedanceControl(setup.cfg.hand_impedance, setup.cfg.controller.period))
        blocks.connect(("est", "hand_wrenches"), ("impedance", "hand_wrenches"))
        blocks.connect(("hands_active", "y0"), ("impedance", "hands_active"))
        for s in HANDS:
            blocks.connect(("ref", f"{s}_hand_pose"), ("impedance", f"{s}_hand_pose"))
            blocks.connect(("ref", f"{s}_hand_wrench"), ("impedance", f"{s}_hand_wrench"))
            blocks.connect(("impedance", f"{s}_hand_pose_command"), ("ik", f"{s}_hand_pose"))
    else:
        for s in HANDS:
            blocks.connect(("ref", f"{s}_hand_pose"), ("ik", f"{s}_hand_pose"))


def add_loads(blocks: Blocks, setup: ScenarioSetup, world: World) -> None:
    """External wrenches as ExternallyAppliedSpatialForces: ``sim.loads`` on robot bodies, and the hand tasks'
    reference and disturbance profiles at their grippers (where the wrist F/T reads them)."""
    cfg, plant, robot = setup.cfg, world.plant, world.robot
    sources = []
    loads = body_loads(cfg, plant, robot)
    if loads:
        sources.append(blocks.add("loads", WrenchLoads(loads, cfg.sim.time_step, cfg.duration + 1.0)))
    hands = hand_loads(setup, robot)
    if hands:
        sources.append(blocks.add("hand_loads", WrenchLoads(hands, cfg.sim.time_step, cfg.duration + 1.0)))
    if len(sources) == 1:
        blocks.builder.Connect(sources[0].get_output_port(), plant.get_applied_spatial_force_input_port())
    elif len(sources) > 1:
        mux = blocks.builder.AddNamedSystem("applied_forces", ExternallyAppliedSpatialForceMultiplexer(len(sources)))
        for i, src in enumerate(sources):
            blocks.builder.Connect(src.get_output_port(), mux.get_input_port(i))
        blocks.builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())


def body_loads(cfg: ScenarioConfig, plant, robot) -> list:
    """(body, point, profile) of every external load the scenario applies to the robot's bodies."""
    out = []
    for i, load in enumerate(cfg.sim.loads):
        if not load.body:
            body = robot.base_body
        elif plant.HasBodyNamed(load.body, robot.instance):
            body = plant.GetBodyByName(load.body, robot.instance)
        else:
            raise ConfigError(f"sim.loads[{i}].body: no body {load.body!r} in the robot (\"\": its floating base)")
        out.append((body, np.asarray(load.point, float), wrench_profile(load.profile)))
    return out


def hand_loads(setup: ScenarioSetup, robot) -> list:
    """For each hand with a task, its reference and disturbance profiles (times ``plan.hand_force_scale``) applied
    at its gripper point on the wrist sensor link. The ReferenceGenerator knows the reference part only."""
    plan_cfg = setup.cfg.plan
    out = []
    for side, active in zip(HANDS, setup.active_hands):
        hand = getattr(plan_cfg, f"{side}_hand")
        if not active:
            continue
        scale = plan_cfg.hand_force_scale
        profiles = [wrench_profile(hand.reference, scale), wrench_profile(hand.disturbance, scale)]
        if all(p.is_zero for p in profiles):
            continue
        point = np.asarray(robot.model.hands[side].gripper_offset, float)
        out.append((robot.hand_bodies[side], point, profiles))
    return out
