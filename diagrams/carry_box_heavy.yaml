description: "Carry a 15 kg box (kappa about 1.24) at chest height, 0.3 m in front: walk 2 m forward, then turn 90 deg in place"
duration: 23.0
plan:
  footsteps:
    kind: walk
    start_time: 1.0
    step_duration: 0.8
    double_support_ratio: 0.125
    segments: [[2.0, 0.0, 0.0], [0.0, 0.0, 90.0]]
object:
  kind: box                          # lomanip/objects/box.py, models/box.yaml (0.3 x 0.4 x 0.3 m)
  actual: {mass: 15.0}               # the controller expects the same (object.expected defaults to actual)
  offset: [0.3, 0.0, 1.0, 0.0, 0.0, 0.0]   # the box's pose in the plan's walking (feet midpoint) frame
  # each gripper holds a side of the box through a LinearBushingRollPitchYaw, stiff enough to carry it
  grasp: {force_stiffness: 10000.0, force_damping: 300.0, torque_stiffness: 200.0, torque_damping: 4.0}
analysis:
  force_phases:
    - {name: walk, start: 1.0, end: 16.0}
