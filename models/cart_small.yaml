# A smaller pushed cart (authored for lomanip) for robots of about 1.3 m: the handle bar at 0.75 m, a 0.6 x 0.5 x 0.45 m
# body. Cart frame: origin on the floor at the cart's rear-bottom edge centre, x forward, z up.
description: "5 kg sliding cart with its handle bar at 0.75 m, four sliding pads"
mass: 5.0
com: [0.3, 0.0, 0.2]
box_size: [0.6, 0.5, 0.45]
box_center: [0.3, 0.0, 0.225]
handle_center: [-0.25, 0.0, 0.75]
handle_length: 0.5
handle_radius: 0.015
grasp_points: [[-0.25, 0.2, 0.75], [-0.25, -0.2, 0.75]]   # left, right hand
pad_points: [[0.03, 0.22], [0.03, -0.22], [0.57, 0.22], [0.57, -0.22]]
pad_radius: 0.01
pad_friction: 1.0
pad_stiffness: 1.0e+5
pad_relaxation_time: 0.0
floor_friction: 0.1
