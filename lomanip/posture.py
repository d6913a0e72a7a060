"""The nominal posture of a robot, solved from its data by the whole-body IK (``lomanip.ik``), and the controller's
robot model that holds it.

The model's ``nominal_posture_deg`` gives every joint a seed (0 where it says nothing). The joints whose names contain
one of ``solve_joints`` (the legs), with the floating base, are then solved for: the soles flat on z = 0 at
y = +-standing.feet_width / 2, and the CoM at standing.com_height over their midpoint; the other joints stay at their
seed. The IK is iterated at a fixed step until the task errors are below ``TOLERANCE``; a posture it cannot reach is
a ConfigError naming the model's fields. Solved once per model and process (a second or so).
"""

from __future__ import annotations

import numpy as np

from lomanip.config.controller import IkConfig
from lomanip.config.models import RobotModel
from lomanip.config.schema import ConfigError
from lomanip.ik import IkTargets, WholeBodyIK
from lomanip.layouts import FEET
from lomanip.robot.model import load_robot_model, model_key
from lomanip.robot.plant import Robot, control_plant, seed_joint_positions
from lomanip.spatial import rpy_from_rotation

TOLERANCE = 1e-6  # m (and rad): the largest CoM and sole pose error of a solved posture
MAX_ITERATIONS = 4000
IK_DT = 0.002


def solve_posture(robot: Robot) -> np.ndarray:
    """The nominal configuration (robot positions, floating base first) of ``robot`` (on a control plant), its soles'
    midpoint at the origin."""
    model, plant = robot.model, robot.plant
    stand = model.standing
    seed = seed_joint_positions(robot)
    free = [n for n in robot.joint_names if any(k in n for k in model.solve_joints)]  # the loader checked the keys
    fixed_index = np.array([plant.GetJointByName(n).position_start() for n in robot.joint_names if n not in free],
                           dtype=int)
    ctx = plant.CreateDefaultContext()
    for name, value in seed.items():
        plant.GetJointByName(name).set_angle(ctx, value)
    lowest = min(robot.sole_frames[s].CalcPoseInWorld(ctx).translation()[2] for s in FEET)
    q = plant.GetPositions(ctx).copy()
    q[6] -= lowest
    fixed = q[fixed_index].copy()
    ik = WholeBodyIK(robot, IkConfig(weight_posture=10.0, gain_com=50.0, gain_foot=50.0, gain_orientation=50.0),
                     IK_DT, q)
    w = stand.feet_width / 2
    feet = np.array([[0.0, w, 0.0, 0.0, 0.0, 0.0], [0.0, -w, 0.0, 0.0, 0.0, 0.0]])
    targets = IkTargets(np.array([0.0, 0.0, stand.com_height]), np.zeros(3), feet, np.zeros((2, 6)),
                        np.zeros((2, 6)), np.array([False, False]), 0.0)
    err = np.inf
    for _ in range(MAX_ITERATIONS):
        ik.q_nominal = q.copy()  # the solved joints are not pulled anywhere; the others are held at their seed
        q, _ = ik.step(q, targets)
        q[fixed_index] = fixed
        ik.set_q(q)
        err = max(np.abs(ik.com() - targets.com).max(),
                  *(np.abs(_pose_error(ik, f"{s}_sole", feet[i])).max() for i, s in enumerate(FEET)))
        if err < TOLERANCE:
            return q
    raise ConfigError(
        f"standing: the IK cannot stand the robot with its CoM at com_height = {stand.com_height:g} m and the feet "
        f"{stand.feet_width:g} m apart (error {err:.2g} after {MAX_ITERATIONS} iterations); change standing or "
        f"nominal_posture_deg"
    )


def _pose_error(ik: WholeBodyIK, frame: str, target: np.ndarray) -> np.ndarray:
    p, R = ik.frame_pose(frame)
    return np.concatenate([p - target[:3], rpy_from_rotation(R) - target[3:]])


_SOLVED: dict[str, np.ndarray] = {}


def solved_posture(robot: Robot) -> np.ndarray:
    """``solve_posture`` of the robot's model, cached by the model's data."""
    key = model_key(robot.model)
    if key not in _SOLVED:
        _SOLVED[key] = solve_posture(robot)
    return _SOLVED[key].copy()


def control_robot(model: RobotModel | None = None) -> Robot:
    """The robot alone in a continuous MultibodyPlant without SceneGraph: the controller's kinematic model, with its
    nominal posture (solved once per model and process). Default: the default robot's model."""
    robot = control_plant(model or load_robot_model())
    robot.q_nominal = solved_posture(robot)
    return robot
