# Fig. 6: half of the states lost from 0.4 to 0.5 s (the plant holds the last command); stable, no watchdog trip
name: loss-burst
about: "Fig. 6: half of the states lost from 0.4 to 0.5 s (the plant holds the last command); stable, no watchdog trip"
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
  - {kind: loss, path: state, from: 0.4, to: 0.5, rate: 0.5}
expect:
  stable: true
  max_abs_error_after: {t: 0.8, max: 0.002}
  events: {fault_start: 1, fault_end: 1, watchdog_trip: 0}
