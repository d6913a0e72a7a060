description: "Push the cart 1 m, turn 30 deg along a 1 m radius arc (in 8 s: the feet swing out behind it), push 1 m; friction 0.10 as expected"
duration: 31.0
plan:
  footsteps: {start_time: 1.0, step_duration: 1.0, double_support_ratio: 0.2}
object:
  kind: cart
  follow_distance: 0.65
  expected: {friction: 0.10}   # what the controller plans with
  waypoints:
    - [2.0, 0.65, 0.0, 0.0]
    - [4.0, 0.78, 0.0, 0.0]
    - [10.5, 1.65, 0.0, 0.0]
    - [14.5, 1.909, 0.034, 15.0]
    - [18.5, 2.15, 0.134, 30.0]
    - [25.5, 2.93, 0.584, 30.0]
    - [27.5, 3.016, 0.634, 30.0]
floor:   # the floor under the cart: regions with their true (effective) cart-floor friction
  regions:
    - {name: floor, center: [2.0, 0.5], size: [6.0, 4.0], friction: 0.10}
