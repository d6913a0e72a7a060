base: stand
description: "Unitree G1 stands still for 10 s on its nominal posture (solved by the IK from models/g1.yaml)"
robot: {name: g1}
