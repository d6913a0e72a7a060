#!/usr/bin/env python3
"""Print a robot's nominal posture as the whole-body IK solves it from models/<robot>.yaml (lomanip/posture.py): the
``solve_joints`` (legs) and the floating base for the soles flat at y = +-standing.feet_width / 2 on z = 0 and the CoM
at standing.com_height over their midpoint; the other joints at their seed. Every run solves it this way; this shows
the result, the sole and CoM errors, and the grippers' nominal poses.

    python scripts/solve_nominal_posture.py [--robot jvrc1]
"""

import argparse
import math
import sys

import numpy as np

from lomanip.config import ConfigError
from lomanip.layouts import FEET, HANDS
from lomanip.posture import control_robot
from lomanip.robot import load_robot_model


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="", help="models/<robot>.yaml (default: the default robot)")
    args = ap.parse_args(argv)
    try:
        robot = control_robot(load_robot_model(args.robot))
    except ConfigError as e:
        print(f"solve_nominal_posture: {e}", file=sys.stderr)
        return 2
    plant = robot.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, robot.q_nominal)
    stand = robot.model.standing
    print(f"# {robot.model.description}")
    print(f"# CoM {np.round(plant.CalcCenterOfMassPositionInWorld(ctx), 6).tolist()} (target height "
          f"{stand.com_height:g} m); base at {np.round(robot.q_nominal[4:7], 4).tolist()}")
    for s in FEET:
        print(f"# {s} sole {np.round(robot.sole_frames[s].CalcPoseInWorld(ctx).translation(), 6).tolist()}")
    for s in HANDS:
        print(f"# {s} gripper {np.round(robot.gripper_frames[s].CalcPoseInWorld(ctx).translation(), 4).tolist()}")
    print("nominal posture (deg):")
    for n in robot.joint_names:
        print(f"  {n}: {math.degrees(robot.q_nominal[plant.GetJointByName(n).position_start()]):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
