# Unitree G1 (29 DOF, rev 1.0) from the installed `example-robot-data` package (pip install 'lomanip[robots]').
# Frames are given in the URDF link frames; lengths in m, angles in deg.
description: "Unitree G1 (33.3 kg, 29 actuated joints), F/T-less: massless sensor links added at the ankles and wrists"
urdf:
  distribution: example-robot-data
  path: cmeel.prefix/share/example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf
  extra: robots
floating_base: pelvis
torso: torso_link
# G1 has no force sensors: a massless link welded at each ankle roll link's origin (the ankle) carries the sole
# contact, and one at each palm carries the hand loads, so the welds' reactions are the contact wrenches (an ideal
# sensor between the foot and the ground, and between the hand and its load)
feet:
  left: {body: left_foot_sensor, parent: left_ankle_roll_link, sole_offset: [0.035, 0.0, -0.035]}
  right: {body: right_foot_sensor, parent: right_ankle_roll_link, sole_offset: [0.035, 0.0, -0.035]}
# the URDF's four foot spheres span x -0.05..0.12, y +-0.025..0.03 below the ankle roll link
sole_contact_points: [[0.085, 0.028], [0.085, -0.028], [-0.085, 0.028], [-0.085, -0.028], [0.0, 0.028], [0.0, -0.028]]
sole_sphere_radius: 0.005
sole_box_size: [0.17, 0.056, 0.02]
hands:
  left: {body: left_hand_sensor, parent: left_wrist_yaw_link, xyz: [0.0415, 0.003, 0.0], gripper_offset: [0.06, 0.0, 0.0]}
  right: {body: right_hand_sensor, parent: right_wrist_yaw_link, xyz: [0.0415, -0.003, 0.0], gripper_offset: [0.06, 0.0, 0.0]}
# PD gains [kp, kd] by joint-name part (the first that matches), the URDF's effort limits (5 to 139 N m)
pd_gains:
  default: [5000.0, 50.0]
  wrist_pitch: [300.0, 3.0]
  wrist_yaw: [300.0, 3.0]
  shoulder: [1500.0, 15.0]
  elbow: [1500.0, 15.0]
  wrist_roll: [1000.0, 10.0]
standing: {com_height: 0.62, feet_width: 0.22, min_feet_width: 0.16, sole_half_length: 0.07, sole_half_width: 0.022,
           zmp_inward_offset: 0.01, fall_height: 0.45}   # the base (pelvis) stands at 0.688 m
solve_joints: [hip, knee, ankle]
nominal_posture_deg:
  left_hip_pitch_joint: -20.0
  left_knee_joint: 40.0
  left_ankle_pitch_joint: -20.0
  right_hip_pitch_joint: -20.0
  right_knee_joint: 40.0
  right_ankle_pitch_joint: -20.0
  left_shoulder_pitch_joint: 0.0
  left_shoulder_roll_joint: 10.0
  left_elbow_joint: 15.0
  left_wrist_roll_joint: 10.0
  right_shoulder_pitch_joint: 0.0
  right_shoulder_roll_joint: -10.0
  right_elbow_joint: 15.0
  right_wrist_roll_joint: -10.0
# the ZMP lag rho of (15) per controller period (plant 1 ms), identified standing by scripts/identify_zmp_lag.py
zmp_lag:
  - {period: 0.001, rho: 44.5}
  - {period: 0.002, rho: 51.9}
  - {period: 0.004, rho: 67.6}
  - {period: 0.005, rho: 79.0}
