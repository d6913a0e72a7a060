base: test_case_3
description: "PAL Talos, test case 3 at the paper's magnitude: test case 1's 50 N plus an unplanned +-30 N sinusoid per hand along x, periods 2, 5, 10 s"
robot: {name: talos}
plan: {hand_force_scale: 1.6667}
