"""What the controller knows before its first tick, from the config alone: the control robot, the object, the
initial posture (hands on the object when it is held) and the reference plan."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lomanip.config.controller import IkConfig
from lomanip.config.models import RobotModel
from lomanip.config.scenario import ScenarioConfig
from lomanip.config.schema import ConfigError
from lomanip.dynamics import zmp_scale_offset_arrays
from lomanip.ik import IkTargets, WholeBodyIK, build_tasks
from lomanip.layouts import FEET, HANDS
from lomanip.objects import ManipulatedObject, make_object
from lomanip.plan import ObjectPlan, ReferencePlan, check_applied_hand_loads
from lomanip.posture import control_robot
from lomanip.resolve import resolve, scenario_robot
from lomanip.robot.plant import Robot, nominal_configuration
from lomanip.spatial import rotation_rpy, rpy_from_rotation
from lomanip.systems.pattern_generator import initial_com

GRASP_IK_ITERATIONS = 600
GRASP_TOLERANCE = 2e-3  # m: a grasp point farther than this from its gripper after the IK is out of reach


@dataclass
class ScenarioSetup:
    cfg: ScenarioConfig  # the resolved scenario (lomanip.resolve)
    model: RobotModel
    ctrl: Robot  # the controller's kinematic model
    plan: ReferencePlan
    q0: np.ndarray  # initial configuration of the robot
    q_posture: np.ndarray  # the IK's posture target
    object: ManipulatedObject | None = None
    object_pose0: np.ndarray | None = None  # its initial pose (6)
    grasp_rotations: dict | None = None  # hand -> gripper orientation in the object frame

    @property
    def active_hands(self) -> list[float]:
        """1.0 for each hand with a task (holding the object, or in contact), 0.0 otherwise."""
        held = self.object.held_hands if self.object is not None else ()
        return [float(h in held or getattr(self.cfg.plan, f"{h}_hand").contact) for h in HANDS]


def scenario_setup(cfg: ScenarioConfig) -> ScenarioSetup:
    """Load the robot and the object, solve the initial posture and plan every reference, for the scenario ``cfg``
    resolved (``lomanip.resolve``; resolving a resolved one changes nothing). Everything that can make a plan
    impossible (step limits, feet that cross, hands lifting the robot, an object schedule too fast, a grasp out of
    reach) raises a ConfigError naming the YAML field here, before any plant is built."""
    cfg = resolve(cfg)
    model = scenario_robot(cfg)
    ctrl = control_robot(model)
    build_tasks(cfg.ik, ctrl)  # the IK's added tasks checked against the robot now (their kinds, frames, params)
    mass = cfg.robot.mass
    obj = make_object(cfg)
    start = obj.start_midpoint() if obj is not None else None  # resolve put it into plan.midpoint (in degrees)
    mid = (np.asarray(start, float) if start is not None else
           np.array([cfg.plan.midpoint[0], cfg.plan.midpoint[1], math.radians(cfg.plan.midpoint[2])]))
    q0, q_posture = nominal_configuration(ctrl, mid), ctrl.q_nominal
    pose0, rotations, object_plan = None, None, None
    if obj is not None:
        pose0 = obj.planned_pose(np.zeros(1), mid[None, :])[0]
        com0 = start_com(cfg, obj, mid, pose0, mass)
        q0, rotations = grasp_configuration(cfg, ctrl, obj, mid, pose0, com0)
        q_posture = q0
        object_plan = ObjectPlan(obj, rotations)
    plan = ReferencePlan.from_config(cfg, hand_defaults(ctrl, cfg.plan.midpoint), obj=object_plan)
    check_applied_hand_loads(cfg, plan)
    return ScenarioSetup(cfg, model, ctrl, plan, q0, q_posture, obj, pose0, rotations)


def start_com(cfg: ScenarioConfig, obj, mid: np.ndarray, pose0: np.ndarray, mass: float) -> np.ndarray:
    """The PG's CoM at t = 0 (xy) for the object's planned wrenches at rest at the start, the feet's ZMP at ``mid``
    (so the robot starts leaning as the plan does: an object held in front pulls it forward from the first tick)."""
    times = np.arange(3) * cfg.controller.period
    poses = np.repeat(pose0[None, :], times.size, axis=0)
    wrenches = obj.planned_hand_wrenches(times, poses)
    R = rotation_rpy(pose0[3:])
    points = obj.grasp_points()
    held = [h for h in HANDS if h in obj.held_hands]
    positions = np.array([[pose0[:3] + R @ points[h] for h in held]])
    forces = cfg.plan.hand_force_scale * np.array([[wrenches[h][0][0] for h in held]])
    moments = cfg.plan.hand_force_scale * np.array([[wrenches[h][1][0] for h in held]])
    kappa, gamma = zmp_scale_offset_arrays(mass, positions, forces, moments, 0.0, check=False)
    return initial_com(kappa[0], gamma[0], mid[:2], cfg.pg.kappa, cfg.pg.hand_wrenches)


def grasp_configuration(cfg: ScenarioConfig, ctrl, obj, mid: np.ndarray, pose0: np.ndarray,
                        com0: np.ndarray | None = None):
    """The robot's configuration with its grippers on the object's grasp points at the start (whole-body IK on the
    control robot: feet beside each other at ``mid``, CoM at ``com0`` (default: over ``mid``), grippers keeping
    their nominal orientation), and each gripper's orientation in the object frame. ConfigError when a grasp point is
    out of reach."""
    q = nominal_configuration(ctrl, mid)
    ik = WholeBodyIK(ctrl, IkConfig(), cfg.controller.period, q)
    ik.set_q(q)
    feet = np.zeros((2, 6))
    for i, s in enumerate(FEET):
        p, _ = ik.frame_pose(f"{s}_sole")
        feet[i, :3], feet[i, 5] = p, mid[2]
    R_obj = rotation_rpy(pose0[3:])
    points = obj.grasp_points()
    hands, active, rotations = np.zeros((2, 6)), np.zeros(2, dtype=bool), {}
    for i, s in enumerate(HANDS):
        _, R = ik.frame_pose(f"{s}_gripper")
        hands[i, 3:] = rpy_from_rotation(R)
        if s in obj.held_hands:
            hands[i, :3] = pose0[:3] + R_obj @ points[s]
            active[i] = True
            rotations[s] = R_obj.T @ R
    com = mid[:2] if com0 is None else com0
    targets = IkTargets(np.array([com[0], com[1], cfg.plan.com_height]), np.zeros(3), feet, np.zeros((2, 6)), hands,
                        active, mid[2])
    for _ in range(GRASP_IK_ITERATIONS):
        q, _ = ik.step(q, targets)
    ik.set_q(q)
    for i, s in enumerate(HANDS):
        if not active[i]:
            continue
        err = np.linalg.norm(ik.frame_pose(f"{s}_gripper")[0] - hands[i, :3])
        if err > GRASP_TOLERANCE:
            raise ConfigError(
                f"{obj.reach_field}: the {s} grasp point {hands[i, :3].round(3).tolist()} is out of the {s} hand's "
                f"reach (closest {err:.3f} m); change {obj.reach_field} or the object's grasp points"
            )
    return q, rotations


def hand_defaults(robot, midpoint_deg) -> dict:
    """The grippers' world poses (xyz rpy) in the nominal posture with the feet midpoint at ``midpoint_deg``."""
    q = nominal_configuration(robot, (midpoint_deg[0], midpoint_deg[1], math.radians(midpoint_deg[2])))
    ctx = robot.plant.CreateDefaultContext()
    robot.plant.SetPositions(ctx, robot.instance, q)
    out = {}
    for h in HANDS:
        X = robot.gripper_frames[h].CalcPoseInWorld(ctx)
        out[h] = np.concatenate([X.translation(), rpy_from_rotation(X.rotation().matrix())])
    return out
