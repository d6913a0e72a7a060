"""The closed loop of Fig. 1 around the simulated robot, built one concern at a time in the figure's order: the world;
pattern generation; the stabilization chain estimator -> ST -> QP -> foot damping -> IK; the hand chain; the loads;
the object's observer; logging."""

from __future__ import annotations

import gc
import math
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource

from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError
from lomanip.diagram.blocks import Blocks, BlockSpec, add_logging, collect_log, run_meta
from lomanip.diagram.planner import add_pattern_generation
from lomanip.diagram.setup import ScenarioSetup, scenario_setup
from lomanip.diagram.world import World, add_world
from lomanip.dynamics import omega as lipm_omega
from lomanip.logs import Log
from lomanip.metrics import POSITION_MAX, VELOCITY_MAX, first_implausible_row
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

FALL_CHECK_PERIOD = 0.01  # s: how often a fall, and a simulation that blew up, is looked for
DIVERGED = "diverged"  # the fall_reason of a simulation that blew up (a state no humanoid reaches: lomanip.metrics)


class DivergenceCheck:
    """Whether the simulated state is one no humanoid reaches (the bounds of ``lomanip.metrics``): a generalized
    velocity beyond VELOCITY_MAX, a floating body's coordinate beyond POSITION_MAX, a non-finite position. One array
    of the plant's state against one precomputed array of bounds: cheap enough for every fall check. (The F/T forces
    are the log's to check, ``first_implausible_row``: evaluating them between ticks would run the estimator again.)"""

    def __init__(self, plant, root_context):
        self._plant, self._context = plant, plant.GetMyContextFromRoot(root_context)
        nq = plant.num_positions()
        # |x| <= bound for every state value: a coordinate of a floating body POSITION_MAX, a velocity VELOCITY_MAX,
        # any other position (joint angles, quaternions) the largest float (only inf and NaN fail it)
        self._bounds = np.full(nq + plant.num_velocities(), np.finfo(float).max)
        self._bounds[nq:] = VELOCITY_MAX
        for index in plant.GetFloatingBaseBodies():
            start = plant.get_body(index).floating_positions_start()
            self._bounds[start + 4:start + 7] = POSITION_MAX  # [qw, qx, qy, qz, x, y, z]
        self._num_positions = nq

    def __call__(self) -> str:
        """What is beyond plausibility now, "" when nothing is."""
        x = self._plant.GetPositionsAndVelocities(self._context)
        within = np.abs(x) <= self._bounds  # NaN fails too
        if within.all():
            return ""
        i = int(np.argmin(within))
        name = self._plant.GetStateNames(False)[i]
        if i >= self._num_positions:
            return f"velocity {name} = {x[i]:.3g} (beyond {VELOCITY_MAX:g} m/s or rad/s)"
        return f"position {name} = {x[i]:.3g}" + (f" (beyond {POSITION_MAX:g} m)" if np.isfinite(x[i]) else "")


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

    @property
    def robot_weight(self) -> float:
        """The simulated robot's weight [N]: its mass in the plant times gravity."""
        plant = self.plant
        mass = plant.CalcTotalMass(plant.CreateDefaultContext(), [self.robot.instance])
        return float(mass * np.linalg.norm(plant.gravity_field().gravity_vector()))

    def simulate(self, duration: float | None = None, progress: bool | str | Progress = False,
                 stop=None) -> tuple[Log, dict]:
        """Run until ``duration`` (default: the scenario's), a fall (base tilt > sim.fall_tilt_deg or the floating base
        below sim.fall_height, checked from the first plant step on), a simulation that blows up (``DivergenceCheck``,
        at the same checks; or the simulator failing amid such a state) or ``stop`` (a ``threading.Event``: set it,
        e.g. from a SIGINT handler, to end the run early with its log so far). ``progress``: False, True (a bar on a
        terminal, status lines otherwise), a ``lomanip.progress.Progress`` mode or a Progress. Returns the log and
        {"fell", "fall_time", "fall_reason", "diverged", "divergence", "interrupted", "sim_time", "wall_time"}.

        A run that blew up "fell" with fall_reason DIVERGED at the first time its state (``DivergenceCheck``) or its
        log (``lomanip.metrics.first_implausible_row``: any non-finite value, and the F/T forces) was implausible
        (``divergence`` says how; a log with such a row is a divergence whatever ended the run). Its log ends before
        that, at the last row both passed."""
        cfg = self.cfg
        duration = cfg.duration if duration is None else duration
        sim = Simulator(self.diagram)
        root = sim.get_mutable_context()
        plant_ctx = self.plant.GetMyContextFromRoot(root)
        base = self.robot.base_body
        cos_tilt = math.cos(math.radians(cfg.sim.fall_tilt_deg))
        fall = {"fell": False, "fall_time": None, "fall_reason": "", "diverged": False, "divergence": "",
                "interrupted": False}
        if isinstance(progress, Progress):
            bar = progress
        else:
            bar = Progress(duration, "lomanip", {True: "auto", False: "off", None: "off"}.get(progress, progress))
        next_check, last_sane = [0.0], [0.0]  # the next check's time; the last time the whole state passed one
        implausible = DivergenceCheck(self.plant, root)

        def diverged(t: float, what: str) -> None:
            fall.update(fell=True, fall_time=t, fall_reason=DIVERGED, diverged=True, divergence=what)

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
            what = implausible()
            if what:
                diverged(t, what)
                return EventStatus.ReachedTermination(None, DIVERGED)
            last_sane[0] = t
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
        failure = None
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
        except Exception as e:  # noqa: BLE001 -- judged below: a blow-up's consequence, or raised again
            failure = e
        finally:
            if gc_was_enabled:
                gc.enable()
        wall = _time.perf_counter() - t0
        log = collect_log(self.logger, run_meta(cfg, "closed_loop", self.world.robot),
                          self.logger.GetMyContextFromRoot(root))
        bad = first_implausible_row(log, self.robot_weight)
        failed = "" if failure is None else f"; then the simulation failed ({type(failure).__name__})"
        if failure is not None:
            # the simulator (or a block) failed: a blow-up if the state it failed from, or the log, was implausible
            what = implausible() or (bad[1] if bad is not None else "")
            if not what:
                raise failure
            diverged(root.get_time(), what + failed)
        if bad is not None and not (fall["diverged"] and fall["fall_time"] <= log.time[bad[0]]):
            diverged(float(log.time[bad[0]]), bad[1] + failed)  # the log shows it first
        if fall["diverged"]:
            # the log up to the last check the whole state passed, and before its first implausible row
            log = log.head(min(int(np.searchsorted(log.time, last_sane[0], side="right")),
                               log.time.size if bad is None else bad[0]))
        t_end = min(root.get_time(), duration, fall["fall_time"] if fall["diverged"] else math.inf)
        outcome = (f"diverged at {fall['fall_time']:.3f} s ({fall['divergence']})" if fall["diverged"] else
                   f"fell at {fall['fall_time']:.2f} s ({fall['fall_reason']})" if fall["fell"] else
                   "interrupted" if fall["interrupted"] else "stood")
        bar.close(t_end, outcome)
        return log, dict(fall, sim_time=t_end, wall_time=wall)


def build_closed_loop(cfg: ScenarioConfig, blocks: Sequence[BlockSpec] = (), zmp_offset=None) -> ClosedLoop:
    """The plant with the robot and the object, and every block of Fig. 1 (docs/design.md), logged at the controller
    period, for the scenario ``cfg`` (resolved here: ``lomanip.resolve``). ``blocks``: more blocks to add to the loop
    (a user's: each reads the loop's signals by name, "block.signal", may feed inputs of the loop's blocks instead of
    what fed them, and the signals it declares in ``LOGGED`` are logged under its name). ``zmp_offset``: optional Drake trajectory (2 rows) added to the ST's command ZMP (ZMP-lag
    identification)."""
    setup = scenario_setup(cfg)
    builder = DiagramBuilder()
    world = add_world(builder, setup)
    loop = Blocks(builder)
    loop.source("plant.robot_state", world.plant.get_state_output_port(world.robot.instance))
    loop.source("plant.reaction_forces", world.plant.get_reaction_forces_output_port())
    add_pattern_generation(loop, setup.cfg, setup.plan)
    add_stabilization(loop, setup, world, zmp_offset)
    add_hand_chain(loop, setup)
    add_loads(loop, setup, world)
    if world.object is not None:
        instance = world.object.instance
        loop.source("plant.object_state", world.plant.get_state_output_port(instance))
        loop.add("object", ObjectObserver(world.plant.num_positions(instance), world.plant.num_velocities(instance)),
                 {"state": "plant.object_state"})
    for spec in blocks:
        loop.add_spec(spec)
    loop.connect()
    # the joint torques the plant applied (feed-forward + its PD servos, within the effort limits), per actuator
    actuation = world.plant.get_net_actuation_output_port(world.robot.instance)
    logger = add_logging(loop, setup.cfg.controller.period, full=setup.cfg.sim.log == "full",
                         ports={"plant.actuation": actuation})
    return ClosedLoop(setup.cfg, builder.Build(), world, setup, loop.systems, logger, loop.faces)


def _per_side(sides, pattern: str, source: str) -> dict:
    """{pattern with each side: source with it}: the same wire for both feet or both hands."""
    return {pattern.format(s): source.format(s) for s in sides}


def add_stabilization(loop: Blocks, setup: ScenarioSetup, world: World, zmp_offset=None) -> None:
    """F/T sensors and the estimator (measured CoM, DCM, ZMP, hand wrenches), the DCM stabilizer (section V), the
    touchdown logic, the wrench-distribution QP, foot damping and the whole-body IK, which drives the plant's
    servos (through the target interpolator) with a feed-forward torque."""
    cfg, plan = setup.cfg, setup.plan
    builder, plant, robot = loop.builder, world.plant, world.robot
    dt, w = cfg.controller.period, lipm_omega(cfg.plan.com_height)
    sensors = {f"{s}_foot": robot.sensor_joints[f"{s}_foot"] for s in FEET}
    sensors |= {f"{s}_hand": robot.sensor_joints[f"{s}_hand"] for s in HANDS}
    loop.add("ft", ForceTorqueSensor(plant, sensors), {"reaction_forces": "plant.reaction_forces"})
    loop.add("est", StateEstimator(setup.ctrl, w), {
        "robot_state": "plant.robot_state",
        **_per_side(FEET, "{}_foot_ft", "ft.{}_foot"), **_per_side(HANDS, "{}_hand_ft", "ft.{}_hand")})

    offset = ConstantVectorSource(np.zeros(2)) if zmp_offset is None else TrajectorySource(zmp_offset)
    loop.add("zmp_offset", offset)
    loop.add("st", DcmStabilizer(cfg.st, dt, cfg.robot.mass, w, cfg.st.zmp_lag_rho), {
        "com_desired": "pg.com", "com_vel_desired": "pg.com_vel", "com_acc_desired": "pg.com_acc",
        "zmp_desired": "pg.zmp", "kappa_desired": "pg.kappa", "gamma_desired": "pg.gamma",
        "com": "est.com", "com_vel": "est.com_vel", "zmp": "est.zmp", "hand_wrenches": "est.hand_wrenches",
        "zmp_command_offset": "zmp_offset.y0"})
    loop.add("contact", TouchdownDetector(cfg.sim.touchdown_window, cfg.sim.touchdown_force), {
        "contact_phase": "ref.contact_phase", "swing_remaining": "ref.swing_remaining",
        "foot_forces": "est.foot_forces"})
    loop.add("qp", WrenchDistributionQP(cfg.qp, cfg.robot.sole_half_length, cfg.robot.sole_half_width,
                                        ankles_in_soles(setup.model)), {
        "net_wrench": "st.net_wrench", "contact_phase": "contact.contact_phase",
        **_per_side(FEET, "{}_foot_pose", "ref.{}_foot_pose")})
    loop.add("damping", FootDampingControl(cfg.damping, dt), {
        "contact_phase": "contact.contact_phase",
        **_per_side(FEET, "{}_foot_pose", "ref.{}_foot_pose"),
        **_per_side(FEET, "{}_foot_velocity", "ref.{}_foot_velocity"),
        **_per_side(FEET, "{}_foot_wrench_desired", "qp.{}_foot_wrench_sole"),
        **_per_side(FEET, "{}_foot_wrench_measured", "est.{}_foot_wrench_sole")})
    loop.add("ik", DifferentialIK(setup.ctrl, cfg.ik, dt, setup.q0, setup.q_posture,
                                  np.array([*plan.ext_zmp[0], plan.com_height])), {
        "com_target": "st.com_target", "com_vel_target": "st.com_vel_target", "com_acc_command": "st.com_acc_command",
        "contact_phase": "contact.contact_phase", "hand_wrenches": "st.hand_wrenches_filtered",
        **_per_side(FEET, "{}_foot_pose", "damping.{}_foot_pose_command"),
        **_per_side(FEET, "{}_foot_velocity", "damping.{}_foot_velocity_command"),
        **_per_side(FEET, "{}_sole_measured", "est.{}_sole_pose"),
        **_per_side(FEET, "{}_foot_wrench", "qp.{}_foot_wrench")})
    builder.Connect(loop.out("ik.feedforward_torque"), plant.get_actuation_input_port(robot.instance))
    if cfg.ik.servo_interpolation:
        loop.add("servo", ServoTargetInterpolator(plant.num_actuated_dofs(robot.instance), dt, cfg.sim.time_step),
                 {"desired_state": "ik.desired_state"})
        builder.Connect(loop.out("servo.desired_state"), plant.get_desired_state_input_port(robot.instance))
    else:
        builder.Connect(loop.out("ik.desired_state"), plant.get_desired_state_input_port(robot.instance))


def add_hand_chain(loop: Blocks, setup: ScenarioSetup) -> None:
    """Which hands have a task, and the hand impedance between their references and the IK (or the references
    straight to the IK when it is off or no hand has a task)."""
    active = setup.active_hands
    loop.add("hands_active", ConstantVectorSource(active))
    loop.wire("ik", {"hands_active": "hands_active.y0"})
    if setup.cfg.hand_impedance.enabled and any(active):
        loop.add("impedance", HandImpedanceControl(setup.cfg.hand_impedance, setup.cfg.controller.period), {
            "hand_wrenches": "est.hand_wrenches", "hands_active": "hands_active.y0",
            **_per_side(HANDS, "{}_hand_pose", "ref.{}_hand_pose"),
            **_per_side(HANDS, "{}_hand_wrench", "ref.{}_hand_wrench")})
        loop.wire("ik", _per_side(HANDS, "{}_hand_pose", "impedance.{}_hand_pose_command"))
    else:
        loop.wire("ik", _per_side(HANDS, "{}_hand_pose", "ref.{}_hand_pose"))


def add_loads(loop: Blocks, setup: ScenarioSetup, world: World) -> None:
    """External wrenches as ExternallyAppliedSpatialForces: ``sim.loads`` on robot bodies, and the hand tasks'
    reference and disturbance profiles at their grippers (where the wrist F/T reads them)."""
    cfg, plant, robot = setup.cfg, world.plant, world.robot
    sources = []
    loads = body_loads(cfg, plant, robot)
    if loads:
        sources.append(loop.add("loads", WrenchLoads(loads, cfg.sim.time_step, cfg.duration + 1.0)))
    hands = hand_loads(setup, robot)
    if hands:
        sources.append(loop.add("hand_loads", WrenchLoads(hands, cfg.sim.time_step, cfg.duration + 1.0)))
    if len(sources) == 1:
        loop.builder.Connect(sources[0].get_output_port(), plant.get_applied_spatial_force_input_port())
    elif len(sources) > 1:
        mux = loop.builder.AddNamedSystem("applied_forces", ExternallyAppliedSpatialForceMultiplexer(len(sources)))
        for i, src in enumerate(sources):
            loop.builder.Connect(src.get_output_port(), mux.get_input_port(i))
        loop.builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())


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
