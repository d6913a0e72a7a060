description: "Main job: push a 10 kg cart 2 m across floor regions of effective friction 0.10, 0.25, 0.05 while expecting 0.10"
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
hand_impedance: {enabled: true}
