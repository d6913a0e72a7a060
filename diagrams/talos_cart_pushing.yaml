base: cart_pushing
description: "PAL Talos pushes a 15 kg cart (the 10 kg cart's forces scaled by weight, 93.3 / 62.4 kg) 2 m across floor regions of effective friction 0.10, 0.25, 0.05 while expecting 0.10"
robot: {name: talos}
object:
  actual: {mass: 15.0}
  expected: {mass: 15.0, friction: 0.10}
