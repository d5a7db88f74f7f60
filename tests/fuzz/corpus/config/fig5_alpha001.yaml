# Paper Fig. 5c operating point: alpha = 0.01 with the Fig. 5 gains (root locus versus g_DOb).
name: fig5-alpha0.01
mode: lockstep
duration: 1.0
sample_time: 1.0e-3
plant:
  inertia: 0.003
  torque_constant: 0.25
  initial: {position: 0.0, velocity: 0.0}
  disturbance:
    load_steps: []
    friction: {coulomb: 0.0, coulomb_velocity: 0.01, viscous: 0.0}
  watchdog_samples: 20
controller:
  alpha: 0.01
  nominal_torque_constant: 0.25
  dob: {bandwidth: 750.0, variant: paper}
  pd: {kp: 1000.0, kd: 250.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
network:
  domain: 0
  profile: loopback
output: {dir: runs}
