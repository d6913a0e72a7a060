base: stand
description: "PAL Talos stands still for 10 s on its nominal posture (solved by the IK from models/talos.yaml)"
robot: {name: talos}
