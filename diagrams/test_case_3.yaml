description: "Test case 3 (Fig. 10): test case 1's force plus an unplanned +-18 N sinusoid per hand along x, periods 2, 5, 10 s"
duration: 34.0
plan:
  footsteps: {kind: in_place, num_steps: 31, start_time: 3.0, step_duration: 1.0, double_support_ratio: 0.2}
  left_hand:
    contact: true
    reference: {levels: [{time: 1.0, ramp: 1.0, force: [-30.0, 0.0, 0.0]}]}
    disturbance:
      sinusoids:
        - {start: 4.0, period: 2.0, cycles: 3, force: [18.0, 0.0, 0.0]}
        - {start: 10.0, period: 5.0, cycles: 2, force: [18.0, 0.0, 0.0]}
        - {start: 20.0, period: 10.0, cycles: 1.5, force: [18.0, 0.0, 0.0]}
  right_hand:
    contact: true
    reference: {levels: [{time: 1.0, ramp: 1.0, force: [-30.0, 0.0, 0.0]}]}
    disturbance:
      sinusoids:
        - {start: 4.0, period: 2.0, cycles: 3, force: [18.0, 0.0, 0.0]}
        - {start: 10.0, period: 5.0, cycles: 2, force: [18.0, 0.0, 0.0]}
        - {start: 20.0, period: 10.0, cycles: 1.5, force: [18.0, 0.0, 0.0]}
st: {gamma_split_period: 1.0}
analysis:
  force_phases:
    - {name: force, start: 2.5, end: 34.0}
  disturbance_windows:
    - {name: 2s, start: 4.0, end: 10.0, period: 2.0}
    - {name: 5s, start: 10.0, end: 20.0, period: 5.0}
    - {name: 10s, start: 20.0, end: 35.0, period: 10.0}
# the hands hold a fixed handle: no hand impedance (the loads are applied forces, not an object that moves)
hand_impedance: {enabled: false}
