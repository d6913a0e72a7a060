description: "PG planning demo: stepping in place while the hands are pushed backward (30 N each), then pulled up and pushed down (120 N each)"
duration: 12.0
plan:
  com_height: 0.825
  footsteps: {kind: in_place, num_steps: 13, start_time: 1.0, step_duration: 0.8, double_support_ratio: 0.125}
  left_hand:
    contact: true
    position: [0.30, 0.25, 0.85]
    reference:
      levels:
        - {time: 0.5, ramp: 1.0, force: [-30.0, 0.0, 0.0]}
        - {time: 4.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 8.0, ramp: 1.0, force: [0.0, 0.0, -120.0]}
  right_hand:
    contact: true
    position: [0.30, -0.25, 0.85]
    reference:
      levels:
        - {time: 0.5, ramp: 1.0, force: [-30.0, 0.0, 0.0]}
        - {time: 4.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 8.0, ramp: 1.0, force: [0.0, 0.0, -120.0]}
controller: {period: 0.002}
pg: {horizon: 2.0, Q: 1.0, R: 1.0e-8, kappa: model, hand_wrenches: use}
