# A carried box (authored for lomanip). Box frame: at the box's centre, x forward (away from the robot), z up.
description: "5 kg box, 0.3 x 0.4 x 0.3 m, held at the middle of its left and right faces"
mass: 5.0
size: [0.3, 0.4, 0.3]
com: [0.0, 0.0, 0.0]
grasp_points: [[0.0, 0.2, 0.0], [0.0, -0.2, 0.0]]   # left, right hand
