description: "Test case 2 (Figs. 8-9): stepping in place while the hands are pulled up by 120 N each, then pushed down by 120 N each"
duration: 15.5
plan:
  footsteps: {kind: in_place, num_steps: 12, start_time: 3.0, step_duration: 1.0, double_support_ratio: 0.2}
  left_hand:
    contact: true
    reference:
      levels:
        - {time: 1.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 8.0, ramp: 1.6, force: [0.0, 0.0, -120.0]}
  right_hand:
    contact: true
    reference:
      levels:
        - {time: 1.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 8.0, ramp: 1.6, force: [0.0, 0.0, -120.0]}
analysis:
  force_phases:
    - {name: up, start: 4.0, end: 8.0}
    - {name: down, start: 11.0, end: 15.0}
# the hands hold a fixed handle: no hand impedance (the loads are applied forces, not an object that moves)
hand_impedance: {enabled: false}
