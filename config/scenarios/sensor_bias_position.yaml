# Fig. 5: a 0.01 rad position-sensor bias from 0.4 to 0.7 s; the PD regulates the biased measurement, so the true error settles at the bias (a bias is not a torque: the DOb cannot absorb it)
name: sensor-bias-position
about: "Fig. 5: a 0.01 rad position-sensor bias from 0.4 to 0.7 s; the PD regulates the biased measurement, so the true error settles at the bias (a bias is not a torque: the DOb cannot absorb it)"
mode: lockstep
duration: 1.0
sample_time: 1.0e-3
plant:
  inertia: 0.003
  torque_constant: 0.25
controller:
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 750.0, variant: paper}
  pd: {kp: 1000.0, kd: 250.0, derivative_on: error}
  reference: {type: step, amplitude: 0.0, time: 0.0}   # regulation at rest: only the bias moves it
faults:
  - {kind: sensor_bias, from: 0.4, to: 0.7, position: 0.01}
expect:
  diverged: false
  windows:
    - {signal: error, stat: mean, from: 0.45, to: 0.7, min: 0.0099, max: 0.0102}
    - {signal: measured_error, stat: max_abs, from: 0.45, to: 0.7, max: 0.0003}
    - {signal: tau_dis_hat, stat: max_abs, from: 0.4, to: 0.401, min: 5.64, max: 5.65}  # g*J_mn*T_s*K_D*b/T_s
    - {signal: tau_dis_hat, stat: max_abs, from: 0.45, to: 0.7, max: 0.01}   # no steady torque
  max_abs_error_after: {t: 0.75, max: 0.0003}
  events: {fault_start: 1, fault_end: 1}
