base: walk
description: "PAL Talos walks 2 m forward, then turns 90 deg in place (0.8 s steps, step limits 0.15 m / 12.5 deg)"
robot: {name: talos}
