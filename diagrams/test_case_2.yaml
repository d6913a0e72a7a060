description: "Test case 2 (Figs. 8-9): stepping in place while the hands are pulled up by 120 N each, then pushed down by 120 N each"
duration: 15.4
plan:
  footsteps: {kind: in_place, num_steps: 15, start_time: 3.0, step_duration: 0.8}
  left_hand:
    contact: true
    reference:
      levels:
        - {time: 1.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 7.8, ramp: 1.6, force: [0.0, 0.0, -120.0]}
  right_hand:
    contact: true
    reference:
      levels:
        - {time: 1.0, ramp: 1.0, force: [0.0, 0.0, 120.0]}
        - {time: 7.8, ramp: 1.6, force: [0.0, 0.0, -120.0]}
analysis:
  force_phases:
    - {name: up, start: 3.0, end: 7.8}
    - {name: down, start: 9.4, end: 14.2}
