# Fig. 6: the monitor is killed at 0.3 s and restarted at 0.35 s; it resumes the record: complete, every sample, the loop untouched
name: monitor-crash-restart
about: "Fig. 6: the monitor is killed at 0.3 s and restarted at 0.35 s; it resumes the record: complete, every sample, the loop untouched"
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
  - {kind: monitor_crash, at: 0.3}
  - {kind: monitor_restart, at: 0.35}
expect:
  complete: true
  samples: {min: 10000, max: 10000}
  rms_error: {min: 0.141284925946, max: 0.141284925947}
  stable: true
  events: {fault: 2}
