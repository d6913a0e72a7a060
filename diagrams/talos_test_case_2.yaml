base: test_case_2
description: "PAL Talos, test case 2 at the paper's magnitude: stepping in place while the hands are pulled up by 200 N each, then pushed down by 200 N each, 0.25 m ahead of the feet"
robot: {name: talos}
plan:
  hand_force_scale: 1.6667
  # the hands closer than Talos' nominal 0.43 m ahead: there, 400 N pushed down needs more than the torso pitch's
  # 200 N m and the hip pitch's 160 N m (the URDF's limits), and Talos falls in the push-down (docs/robots.md)
  left_hand: {frame: midpoint, position: [0.25, 0.25, 0.95]}
  right_hand: {frame: midpoint, position: [0.25, -0.25, 0.95]}
