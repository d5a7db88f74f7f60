# Fig. 5: a 0.5 rad/s velocity-sensor bias from 0.4 to 0.7 s; the DOb sees its onset as a disturbance impulse (tau_hat jumps by -g*J_mn*b = -1.125 N m) and absorbs it: no steady error
name: sensor-bias-velocity
about: "Fig. 5: a 0.5 rad/s velocity-sensor bias from 0.4 to 0.7 s; the DOb sees its onset as a disturbance impulse (tau_hat jumps by -g*J_mn*b = -1.125 N m) and absorbs it: no steady error"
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
  - {kind: sensor_bias, from: 0.4, to: 0.7, velocity: 0.5}
expect:
  diverged: false
  windows:
    - {signal: tau_dis_hat, stat: min, from: 0.4, to: 0.41, max: -1.0}
    - {signal: tau_dis_hat, stat: max_abs, from: 0.45, to: 0.7, max: 0.01}
    - {signal: error, stat: max_abs, from: 0.4, to: 0.7, min: 0.0015, max: 0.003}
  max_abs_error_after: {t: 0.95, max: 0.003}
  events: {fault_start: 1, fault_end: 1}
