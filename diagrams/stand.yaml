description: "Stand still for 10 s on the nominal half-sitting posture"
duration: 10.0
plan:
  footsteps: {kind: none}
