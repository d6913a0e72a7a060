description: "Roll a 60 kg, 1.1 m bobbin 1.5 m straight, then turn it 45 deg while stepping sideways around it (Fig. 11)"
duration: 37.0
plan:
  footsteps: {start_time: 1.0, step_duration: 1.0, double_support_ratio: 0.2}
object:
  kind: bobbin                       # lomanip/objects/bobbin.py, models/bobbin.yaml
  follow_distance: 0.9               # feet midpoint behind the axle
  # the hands hold the yoke's handles through LinearBushingRollPitchYaw couplings; a firm grip against twist
  # (500 N m/rad): with the cart's softer one the yoke turns in the grip and the bobbin overshoots its turn
  grasp: {force_stiffness: 5000.0, force_damping: 200.0, torque_stiffness: 500.0, torque_damping: 5.0}
  # [t, x, y, yaw_deg] of the axle's centre: roll 1.5 m, rest 1 s, then turn 45 deg in 18 s about the point
  # w^2 / (4 d) = 0.104 m ahead of the axle (the rims' friction then needs sideways hand forces only)
  waypoints:
    - [2.0, 0.9, 0.0, 0.0]
    - [4.0, 1.03, 0.0, 0.0]
    - [14.0, 2.27, 0.0, 0.0]
    - [16.0, 2.4, 0.0, 0.0]
    - [17.0, 2.4, 0.0, 0.0]
    - [20.0, 2.4009, -0.0136, 7.5]
    - [23.0, 2.4035, -0.027, 15.0]
    - [26.0, 2.4079, -0.0399, 22.5]
    - [29.0, 2.414, -0.0521, 30.0]
    - [32.0, 2.4215, -0.0634, 37.5]
    - [35.0, 2.4305, -0.0737, 45.0]
