description: "Cart pushing: the true cart-floor friction x the cart mass, planned with 0.10 and 10 kg"
scenario: cart_pushing
# every region of the floor gets the swept friction; the controller keeps planning with the expected 0.10 and 10 kg
set: [object.expected.friction=0.1, object.expected.mass=10.0]
variants:
  - {name: full}
  - {name: no_compensation, set: [st.force_error_compensation=false]}
  - {name: conventional, set: [pg.hand_wrenches=ignore, st.force_error_compensation=false]}
grid:
  - {name: friction, values: [0.05, 0.2, 0.4, 0.6]}
  - {name: mass, values: [5.0, 20.0, 40.0, 62.0], unit: kg}
assign:
  object.actual.friction: friction
  object.actual.mass: mass
metrics: [object_final_error_m, hand_force_err_rms, max_base_tilt_deg, dcm_error_balance_rms]
plot: {x: friction, y: mass, metric: object_final_error_m}
