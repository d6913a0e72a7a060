#!/usr/bin/env python3
"""Solve JVRC-1's nominal half-sitting posture with the whole-body IK and print it for models/jvrc1.yaml.

Legs (and the floating base) are free; arms, waist, neck and hip yaw are pulled to the overlay's values; the targets
are the soles flat at y = +-nominal_width/2 on z = 0 and the CoM at the plan's height over their midpoint.

    python scripts/solve_nominal_posture.py [--com-height 0.825] [--width 0.21]
"""

import argparse
import math
import sys

import numpy as np

from lomanip.config import IkConfig
from lomanip.robot import control_robot, nominal_joint_positions
from lomanip.systems.diff_ik import IkTargets, WholeBodyIK


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--com-height", type=float, default=0.825)
    ap.add_argument("--width", type=float, default=0.21)
    args = ap.parse_args(argv)
    robot = control_robot()
    plant = robot.plant
    q = plant.GetDefaultPositions().copy()
    q[6] = 0.8
    nominal = nominal_joint_positions(robot)
    legs = [n for n in robot.joint_names if any(k in n for k in ("HIP_P", "HIP_R", "KNEE", "ANKLE"))]
    for n in legs:  # start bent
        q[plant.GetJointByName(n).position_start()] = {"HIP_P": -0.4, "KNEE": 0.8, "ANKLE_P": -0.4}.get(n[2:], 0.0)
    for n, val in nominal.items():
        if n not in legs:
            q[plant.GetJointByName(n).position_start()] = val
    ik = WholeBodyIK(robot, IkConfig(weight_posture=10.0, gain_com=50.0, gain_foot=50.0), 0.002, q)
    w = args.width / 2
    feet = np.array([[0, w, 0, 0, 0, 0], [0, -w, 0, 0, 0, 0]], float)
    targets = IkTargets(np.array([0, 0, args.com_height]), np.zeros(3), feet, np.zeros((2, 6)), np.zeros((2, 6)),
                        np.array([False, False]), 0.0)
    for _ in range(3000):
        ik.q_nominal = q.copy()
        for n, val in nominal.items():
            if n not in legs:
                ik.q_nominal[plant.GetJointByName(n).position_start()] = val
        q, _ = ik.step(q, targets)
    ik.set_q(q)
    print(f"# CoM {ik.com()}, soles {[ik.frame_pose(s)[0].round(6).tolist() for s in ('left_sole', 'right_sole')]}")
    for n in robot.joint_names:
        print(f"  {n}: {math.degrees(q[plant.GetJointByName(n).position_start()]):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
