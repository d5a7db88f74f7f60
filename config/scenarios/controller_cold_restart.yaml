# Fig. 6 tracking a 1 Hz sine: the controller crashes at 0.5 s and restarts cold at 0.501 s (fresh memory: e[k-1] = 0, v[k-1] = 0): a ~59 A current spike
name: controller-cold-restart
about: "Fig. 6 tracking a 1 Hz sine: the controller crashes at 0.5 s and restarts cold at 0.501 s (fresh memory: e[k-1] = 0, v[k-1] = 0): a ~59 A current spike"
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
  - {kind: controller_crash, at: 0.5}
  - {kind: controller_restart, at: 0.501, memory: cold}
expect:
  diverged: false
  max_abs_current_between: {from: 0.501, to: 0.52, max: 80.0}
  windows:
    - {signal: current, stat: max_abs, from: 0.501, to: 0.52, min: 40.0}
  events: {fault: 2, watchdog_trip: 0}
  max_abs_error_after: {t: 0.9, max: 0.035}   # fault-free tracking error 0.0288 + what is left of the transient
