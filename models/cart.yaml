# The pushed cart (authored for lomanip; dimensions from the authors' LocomanipController sample).
# Cart frame: origin on the floor at the cart's rear-bottom edge centre, x forward, z up.
description: "10 kg sliding cart: box body, handle bar at hand height, four sliding pads"
mass: 10.0
com: [0.4, 0.0, 0.3]
box_size: [0.85, 0.8, 0.65]
box_center: [0.425, 0.0, 0.325]
handle_center: [-0.35, 0.0, 1.0]
handle_length: 0.8
handle_radius: 0.015
grasp_points: [[-0.35, 0.30, 1.0], [-0.35, -0.30, 1.0]]   # left, right hand
pad_points: [[0.03, 0.37], [0.03, -0.37], [0.82, 0.37], [0.82, -0.37]]
pad_radius: 0.01
pad_friction: 1.0   # per-geometry coefficient of the pads; regions get the value that combines to the effective one
# Contact of pads and regions: with Drake's defaults (stiffness from the penetration allowance, relaxation time 0.1 s)
# the cart hops while it slides (up to 14 mm at mu 0.5) and the friction it feels is off by up to 7 %; these give
# continuous contact and friction within 2 % (tests/test_cart.py).
pad_stiffness: 1.0e+5
pad_relaxation_time: 0.0
floor_friction: 0.1   # the effective cart-floor coefficient it is made for (the default true and expected friction)
