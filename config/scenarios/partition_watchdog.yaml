# Fig. 6: a 50 ms partition (both paths) at 0.4 s, longer than the 20-sample watchdog: one trip (zero current), one recovery, and the loop settles again
name: partition-watchdog
about: "Fig. 6: a 50 ms partition (both paths) at 0.4 s, longer than the 20-sample watchdog: one trip (zero current), one recovery, and the loop settles again"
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
  - {kind: loss, path: both, from: 0.4, to: 0.45, rate: 1.0}
expect:
  diverged: false
  events: {fault_start: 1, fault_end: 1, watchdog_trip: 1, watchdog_recover: 1}
  windows:
    - {signal: current_applied, stat: max_abs, from: 0.403, to: 0.45, max: 0.0}  # safe state: zero current
  max_abs_error_after: {t: 0.9, max: 0.01}
