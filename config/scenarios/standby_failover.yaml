# Fig. 6 with a hot standby controller: the primary is killed at 0.3 s; the standby has the same memory, so the run equals the fault-free one
name: standby-failover
about: "Fig. 6 with a hot standby controller: the primary is killed at 0.3 s; the standby has the same memory, so the run equals the fault-free one"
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
  standby: true
faults:
  - {kind: controller_crash, at: 0.3}
expect:
  stable: true
  rms_error: {min: 0.141284925946, max: 0.141284925947}
  max_abs_current: {min: 3313.1999999, max: 3313.2000001}
  events: {fault: 1, watchdog_trip: 0}
