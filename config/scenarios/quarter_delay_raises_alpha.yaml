# Fig. 6 at alpha = 25 (x = 2.5 > 2, unstable without delay) is stable with a quarter-sample command delay (alpha limit 20 -> 37.5); the delay ends at 0.5 s and the loop diverges
name: quarter-delay-raises-alpha
about: "Fig. 6 at alpha = 25 (x = 2.5 > 2, unstable without delay) is stable with a quarter-sample command delay (alpha limit 20 -> 37.5); the delay ends at 0.5 s and the loop diverges"
mode: lockstep
duration: 1.0
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
controller:
  alpha: 25.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 1000.0, variant: paper}
  pd: {kp: 1000.0, kd: 25.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
faults:
  - {kind: delay, path: command, from: 0.0, to: 0.5, samples: 0, fraction: 0.25}
expect:
  predicted: {segments: 2, unstable_from: 0.5, max_x: {min: 2.5, max: 2.5}}
  windows:
    - {signal: error, stat: max_abs, from: 0.4, to: 0.5, max: 0.01}   # stable while delayed
  diverged: true
  t_diverge: {min: 0.5, max: 0.52}
  stable: false
