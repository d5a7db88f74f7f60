# Fig. 6 tracking a 1 Hz sine: position and velocity samples frozen for 20 ms at 0.5 s; the plant moves on (>= 0.13 rad off the held value), the loop recovers after
name: sensor-freeze
about: "Fig. 6 tracking a 1 Hz sine: position and velocity samples frozen for 20 ms at 0.5 s; the plant moves on (>= 0.13 rad off the held value), the loop recovers after"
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
  reference: {type: sine, amplitude: 1.0, frequency: 1.0}
faults:
  - {kind: sensor_freeze, from: 0.5, to: 0.52}
expect:
  diverged: false
  windows:
    - {signal: sensor_error, stat: max_abs, from: 0.5, to: 0.52, min: 0.13}
  max_abs_error_after: {t: 0.9, max: 0.035}   # fault-free tracking error 0.0288 + what is left of the transient
  events: {fault_start: 1, fault_end: 1}
