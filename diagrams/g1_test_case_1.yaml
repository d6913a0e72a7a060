base: test_case_1
description: "Unitree G1, test case 1: stepping in place while each hand is pushed backward by 16 N (JVRC-1's 30 N scaled by weight, 33.3 / 62.4 kg)"
robot: {name: g1}
plan: {hand_force_scale: 0.534}
