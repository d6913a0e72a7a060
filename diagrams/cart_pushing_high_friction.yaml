description: "Push the cart 2 m on a high-friction floor (effective 0.5) with the matching expected force (about 25 N per hand)"
duration: 23.0
plan:
  footsteps: {start_time: 1.0, step_duration: 1.0, double_support_ratio: 0.2}
object:
  kind: cart
  follow_distance: 0.65
  expected: {friction: 0.5}   # what the controller plans with
  waypoints: [[2.0, 0.65, 0.0, 0.0], [4.0, 0.78, 0.0, 0.0], [17.0, 2.52, 0.0, 0.0], [19.0, 2.65, 0.0, 0.0]]
floor:   # the floor under the cart: regions with their true (effective) cart-floor friction
  regions:
    - {name: floor, center: [2.0, 0.0], size: [6.0, 4.0], friction: 0.5}
