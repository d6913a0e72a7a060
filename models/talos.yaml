# PAL Robotics Talos (full, v2) from the installed `example-robot-data` package (pip install 'lomanip[robots]').
# Frames are given in the URDF link frames; lengths in m, angles in deg.
description: "PAL Talos (93.3 kg, 30 actuated joints), grippers welded, massless sensor links at the ankles and wrist F/T"
urdf:
  distribution: example-robot-data
  path: cmeel.prefix/share/example-robot-data/robots/talos_data/robots/talos_full_v2_box.urdf
  extra: robots
weld_joints: [gripper_]
floating_base: base_link
torso: torso_2_link
# Talos has wrist F/T sensors but none at the ankles: a massless link welded at each ankle (leg_*_6_link's origin)
# carries the sole contact; at the wrists one on each F/T link carries the hand loads (an ideal sensor there: the
# gripper's own weight is not in it)
feet:
  left: {body: left_foot_sensor, parent: leg_left_6_link, sole_offset: [0.0, 0.0, -0.107]}
  right: {body: right_foot_sensor, parent: leg_right_6_link, sole_offset: [0.0, 0.0, -0.107]}
# the URDF's foot box is 0.21 x 0.13 m
sole_contact_points: [[0.1, 0.06], [0.1, -0.06], [-0.1, 0.06], [-0.1, -0.06], [0.0, 0.06], [0.0, -0.06]]
sole_sphere_radius: 0.01
sole_box_size: [0.21, 0.13, 0.02]
hands:
  left: {body: left_hand_sensor, parent: wrist_left_ft_link, gripper_offset: [0.0, 0.0, -0.12]}
  right: {body: right_hand_sensor, parent: wrist_right_ft_link, gripper_offset: [0.0, 0.0, -0.12]}
# PD gains [kp, kd] by joint-name part (the first that matches), the URDF's effort limits (4 to 300 N m)
pd_gains:
  default: [15000.0, 150.0]
  head: [500.0, 5.0]
  arm_left_5: [2000.0, 20.0]
  arm_right_5: [2000.0, 20.0]
  arm_left_6: [1000.0, 10.0]
  arm_right_6: [1000.0, 10.0]
  arm_left_7: [1000.0, 10.0]
  arm_right_7: [1000.0, 10.0]
  arm: [5000.0, 50.0]
standing: {com_height: 0.87, feet_width: 0.2, min_feet_width: 0.16, sole_half_length: 0.09, sole_half_width: 0.05,
           zmp_inward_offset: 0.02, fall_height: 0.65}   # the base (base_link) stands at 0.968 m
solve_joints: [leg_]
# the seed: PAL's half-sitting (talos.srdf) in deg, but the elbows bent 90 deg (forearms forward, as JVRC-1's: the hands
# in front of the body, where the test cases and the cart hold them)
nominal_posture_deg:
  arm_left_1_joint: 0.0
  arm_left_2_joint: 9.91
  arm_left_4_joint: -90.0
  arm_left_7_joint: 5.73
  arm_right_1_joint: 0.0
  arm_right_2_joint: -9.91
  arm_right_4_joint: -90.0
  arm_right_7_joint: 5.73
  leg_left_3_joint: -23.57
  leg_left_4_joint: 49.24
  leg_left_5_joint: -25.67
  leg_right_3_joint: -23.57
  leg_right_4_joint: 49.24
  leg_right_5_joint: -25.67
# the ZMP lag rho of (15) per controller period (plant 1 ms), identified standing by scripts/identify_zmp_lag.py
# (at 4 and 5 ms the fit saturates in y, rho 5526 to 6908 rad/s, while x gives 357 to 700: longer periods take the
# 2 ms value)
zmp_lag:
  - {period: 0.001, rho: 246.8}
  - {period: 0.002, rho: 338.6}
