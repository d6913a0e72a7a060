description: "Push recovery while stepping in place: a 0.1 s push on the pelvis at 3 s, magnitude x direction"
scenario: step_in_place
duration: 8.0
# direction 0 deg pushes forward (+x), 90 deg to the robot's left
set:
  - "sim.loads=[{body: '', point: [0.0, 0.0, 0.0], profile: {levels: [{time: 3.0, ramp: 0.0, force: [0.0, 0.0, 0.0]}, {time: 3.1, ramp: 0.0, force: [0.0, 0.0, 0.0]}]}}]"
variants:
  - {name: full}
grid:
  - {name: magnitude, values: [100.0, 200.0, 300.0, 400.0, 500.0, 600.0], unit: N}
  - {name: direction, values: [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0], unit: deg, ordered: false}
assign:
  sim.loads[0].profile.levels[0].force: "[magnitude * cos(radians(direction)), magnitude * sin(radians(direction)), 0.0]"
metrics: [max_base_tilt_deg, dcm_error_rms, foot_slip_m]
plot: {x: direction, y: magnitude, metric: max_base_tilt_deg}
