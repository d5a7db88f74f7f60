# Paper Fig. 5 parameters (root loci): J_m = 0.003, K_tau = 0.25, g = 750 rad/s, K_P = 1000,
# K_D = 250, T_s = 1 ms. Pure inertia (no friction, no load) as in the analysis; `doblab analyze`
# sweeps alpha and g_DOb around this point.
name: fig5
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
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob: {bandwidth: 750.0, variant: paper}
  pd: {kp: 1000.0, kd: 250.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
network:
  domain: 0
  profile: loopback
output: {dir: runs}
