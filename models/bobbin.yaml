# A large bobbin (authored for lomanip), scaled to JVRC-1 from the paper's Fig. 11 (HRP-5P, 101 kg, rolled a bobbin of
# about 1.3 m and up to 140 kg): 1.1 m across, 60 kg. Bobbin frame: at the axle's centre, y along the axle.
description: "60 kg bobbin, flanges 1.1 m across and 0.5 m apart, on a yoke the hands hold at 1.0 m"
mass: 60.0
flange_radius: 0.55
flange_thickness: 0.04
flange_spacing: 0.5
core_radius: 0.15
flange_mass_fraction: 0.35
contact_friction: 1.0      # the rims' own coefficient; regions get the value that combines to the effective one
contact_stiffness: 1.0e+5
contact_relaxation_time: 0.0
floor_friction: 0.25       # effective rim-floor coefficient: turning in place needs mu M g w / 2 = 37 N m
yoke_mass: 4.0
yoke_gyration_radius: 0.5
handle_points: [[-0.6, 0.25, 0.45], [-0.6, -0.25, 0.45]]   # left, right, in the yoke frame (axle at its origin)
