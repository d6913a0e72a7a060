description: "cart_pushing over an uneven floor the controller does not know: a 1.5 cm step under the left foot's path, then a 2.5 deg bump (up and down) under the robot and the cart"
duration: 23.0
plan:
  footsteps: {start_time: 1.0, step_duration: 1.0, double_support_ratio: 0.2}
object:
  kind: cart
  follow_distance: 0.65
  expected: {friction: 0.10}   # what the controller plans with
  # each gripper holds the handle through a LinearBushingRollPitchYaw
  grasp: {force_stiffness: 3000.0, force_damping: 100.0, torque_stiffness: 50.0, torque_damping: 1.0}
  # [t, x, y, yaw_deg] of the cart origin: accelerate, cruise at ~0.14 m/s, decelerate
  waypoints: [[2.0, 0.65, 0.0, 0.0], [4.0, 0.78, 0.0, 0.0], [17.0, 2.52, 0.0, 0.0], [19.0, 2.65, 0.0, 0.0]]
floor:   # the floor under the cart: regions with their true (effective) cart-floor friction
  regions:
    - {name: a, center: [0.54, 0.0], size: [2.08, 2.0], friction: 0.10}
    - {name: b, center: [2.045, 0.0], size: [0.93, 2.0], friction: 0.25}
    - {name: c, center: [4.0, 0.0], size: [2.98, 2.0], friction: 0.05}
  # in the plant only: the controller plans on flat ground (model error, as in the paper's Fig. 13B)
  terrain:
    - {name: step, center: [1.0, 0.12], size: [0.5, 0.2], height: 0.015}
    - {name: bump_up, center: [2.1, 0.0], size: [0.6, 3.0], height: 0.0131, slope_deg: 2.5}
    - {name: bump_down, center: [2.7, 0.0], size: [0.6, 3.0], height: 0.0131, slope_deg: -2.5}
hand_impedance: {enabled: true}
