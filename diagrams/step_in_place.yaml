description: "Step in place for 20 s (0.8 s steps, double-support ratio 0.125)"
duration: 20.0
plan:
  footsteps: {kind: in_place, num_steps: 23, start_time: 1.0, step_duration: 0.8, double_support_ratio: 0.125}
