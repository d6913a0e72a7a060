base: cart_pushing
description: "Unitree G1 pushes a 5.3 kg cart (the 10 kg cart's forces scaled by weight, 33.3 / 62.4 kg) 2 m across floor regions of effective friction 0.10, 0.25, 0.05 while expecting 0.10"
robot: {name: g1}
object:
  model: cart_small
  actual: {mass: 5.3}
  expected: {mass: 5.3, friction: 0.10}
  follow_distance: 0.5
