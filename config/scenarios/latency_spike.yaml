# Fig. 6: a 1 ms (10-sample) command latency spike from 0.4 to 0.6 s; the delay margin is 14.6 samples, so the loop stays stable and settles
name: latency-spike
about: "Fig. 6: a 1 ms (10-sample) command latency spike from 0.4 to 0.6 s; the delay margin is 14.6 samples, so the loop stays stable and settles"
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
  - {kind: delay, path: command, from: 0.4, to: 0.6, samples: 10}
expect:
  predicted: {segments: 3, stable: true, max_pole_modulus: {max: 0.9988}}
  stable: true
  max_abs_error_after: {t: 0.8, max: 0.002}
  events: {fault_start: 1, fault_end: 1, watchdog_trip: 0}
