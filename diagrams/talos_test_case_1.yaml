base: test_case_1
description: "PAL Talos, test case 1 at the paper's magnitude: stepping in place while each hand is pushed backward by 50 N"
robot: {name: talos}
plan: {hand_force_scale: 1.6667}   # JVRC-1's files hold the paper's forces x 0.6
