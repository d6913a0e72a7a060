description: "Test case 3's unplanned force: amplitude per hand x period of one sinusoid (two cycles from 4 s)"
scenario: test_case_3
duration: 26.0
# one sinusoid per hand instead of the scenario's three; the swept parameters set its amplitude and period
set:
  - "plan.left_hand.disturbance.sinusoids=[{start: 4.0, period: 2.0, cycles: 2, force: [18.0, 0.0, 0.0]}]"
  - "plan.right_hand.disturbance.sinusoids=[{start: 4.0, period: 2.0, cycles: 2, force: [18.0, 0.0, 0.0]}]"
  - "analysis.disturbance_windows=[]"
variants:
  - {name: full}
  - {name: no_compensation, set: [st.force_error_compensation=false]}
grid:
  - {name: amplitude, values: [0.0, 10.0, 20.0, 30.0, 40.0], unit: N}
  - {name: period, values: [1.0, 2.0, 5.0, 10.0], unit: s}
assign:
  plan.left_hand.disturbance.sinusoids[0].force[0]: amplitude
  plan.right_hand.disturbance.sinusoids[0].force[0]: amplitude
  plan.left_hand.disturbance.sinusoids[0].period: period
  plan.right_hand.disturbance.sinusoids[0].period: period
metrics: [dcm_error_balance_rms, com_error_rms, max_base_tilt_deg]
plot: {x: period, y: amplitude, metric: dcm_error_balance_rms}
