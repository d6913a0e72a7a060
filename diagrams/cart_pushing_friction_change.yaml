description: "Unexpected friction: push the cart 2 m on one region whose effective friction jumps from 0.10 to 0.30 at 10 s while the controller keeps expecting 0.10"
duration: 23.0
plan:
  footsteps: {start_time: 1.0, step_duration: 1.0, double_support_ratio: 0.2}
object:
  kind: cart
  follow_distance: 0.65
  expected: {friction: 0.10}   # what the controller plans with
  waypoints: [[2.0, 0.65, 0.0, 0.0], [4.0, 0.78, 0.0, 0.0], [17.0, 2.52, 0.0, 0.0], [19.0, 2.65, 0.0, 0.0]]
floor:   # the floor under the cart: regions with their true (effective) cart-floor friction
  regions:
    - {name: floor, center: [2.0, 0.0], size: [6.0, 4.0], friction: 0.10}
  friction_changes:
    - {time: 10.0, region: floor, friction: 0.30}
