# Fig. 5 design (alpha = 1, T_s = 1 ms): 1.5 samples of command delay from 0.3 s; the stable alpha range shrinks to (0.0064, 0.58), so alpha = 1 is unstable (max|p| = 1.165) and diverges
name: delay-destabilises-fig5
about: "Fig. 5 design (alpha = 1, T_s = 1 ms): 1.5 samples of command delay from 0.3 s; the stable alpha range shrinks to (0.0064, 0.58), so alpha = 1 is unstable (max|p| = 1.165) and diverges"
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
  reference: {type: step, amplitude: 1.0, time: 0.0}
faults:
  - {kind: delay, path: command, from: 0.3, to: 1.0, samples: 1, fraction: 0.5}
expect:
  predicted: {segments: 2, unstable_from: 0.3, max_pole_modulus: {min: 1.165, max: 1.1652}}
  windows:
    - {signal: error, stat: max_abs, from: 0.2, to: 0.3, max: 0.01}   # stable before the delay
  diverged: true
  t_diverge: {min: 0.3, max: 0.6}
  stable: false
