# Fig. 6: J_m drops 22-fold at 0.8 s (alpha = 22, x = 2.2 > 2): predicted unstable from 0.80 s, and it diverges within a few ms
name: inertia-x-past-2
about: "Fig. 6: J_m drops 22-fold at 0.8 s (alpha = 22, x = 2.2 > 2): predicted unstable from 0.80 s, and it diverges within a few ms"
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
  - {kind: inertia_change, at: 0.8, inertia: 1.3636363636363637e-4}
expect:
  predicted: {segments: 2, unstable_from: 0.8, max_x: {min: 2.19, max: 2.21}}
  diverged: true
  t_diverge: {min: 0.8, max: 0.85}
  stable: false
