base: step_in_place
description: "Unitree G1 steps in place for 20 s (0.8 s steps, double-support ratio 0.125)"
robot: {name: g1}
