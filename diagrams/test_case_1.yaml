description: "Test case 1 (Figs. 6-7): stepping in place while each hand is pushed backward by 30 N, ramped in over 1 s"
duration: 12.0
plan:
  footsteps: {kind: in_place, num_steps: 9, start_time: 3.0, step_duration: 1.0, double_support_ratio: 0.2}
  left_hand:
    contact: true
    reference: {levels: [{time: 1.0, ramp: 1.0, force: [-30.0, 0.0, 0.0]}]}
  right_hand:
    contact: true
    reference: {levels: [{time: 1.0, ramp: 1.0, force: [-30.0, 0.0, 0.0]}]}
analysis:
  force_phases:
    - {name: force, start: 2.5, end: 12.0}
    - {name: ramp, start: 1.0, end: 3.0}
# the hands hold a fixed handle: no hand impedance (the loads are applied forces, not an object that moves)
hand_impedance: {enabled: false}
