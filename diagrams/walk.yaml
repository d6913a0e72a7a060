description: "Walk 2 m forward, then turn 90 deg in place (0.8 s steps, step limits 0.15 m / 12.5 deg)"
duration: 23.0
plan:
  footsteps:
    kind: walk
    start_time: 1.0
    step_duration: 0.8
    double_support_ratio: 0.125
    segments: [[2.0, 0.0, 0.0], [0.0, 0.0, 90.0]]
