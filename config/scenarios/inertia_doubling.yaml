# Fig. 6: J_m doubles at 0.5 s (0.003 -> 0.006), so alpha halves (x = 0.1 -> 0.05); still stable, the DOb absorbs the change
name: inertia-doubling
about: "Fig. 6: J_m doubles at 0.5 s (0.003 -> 0.006), so alpha halves (x = 0.1 -> 0.05); still stable, the DOb absorbs the change"
mode: lockstep
duration: 1.0
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
controller:
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 1000.0, variant: paper}
  pd: {kp: 1000.0, kd: 25.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
faults:
  - {kind: inertia_change, at: 0.5, inertia: 0.006}
expect:
  predicted: {segments: 2, stable: true, max_x: {min: 0.1, max: 0.1}, min_x: {min: 0.05, max: 0.05}}
  stable: true
  max_abs_error_after: {t: 0.8, max: 0.002}
