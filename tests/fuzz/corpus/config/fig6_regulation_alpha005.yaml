# Paper Fig. 6a with alpha = 0.05 (alpha << 1, the blue curves): x = 0.005, but the outer loop is
# close to the lower end of the stable alpha interval (Eq. 6 gives alpha > 0.0375): poorly damped.
name: fig6-regulation-alpha0.05
mode: lockstep
duration: 1.0
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
  current_limit: null
  initial: {position: 0.0, velocity: 0.0}
  disturbance:
    load_steps: [{time: 0.5, torque: 0.2}]
    sine: {amplitude: 0.0, frequency: 0.0}
    friction: {coulomb: 0.05, coulomb_velocity: 0.01, viscous: 0.002}
  sensor:
    velocity_bandwidth: null
    velocity_noise_std: 0.0
    encoder_counts: null
    seed: 1
  watchdog_samples: 20
controller:
  alpha: 0.05
  nominal_torque_constant: 0.25
  dob: {bandwidth: 1000.0, variant: paper}
  pd: {kp: 1000.0, kd: 25.0, derivative_on: error}
  reference: {type: step, amplitude: 1.0, time: 0.0}
network:
  domain: 0
  profile: loopback
  state_delay:   {samples: 0, fraction: 0.0, jitter: null}
  command_delay: {samples: 0, fraction: 0.0, jitter: null}
  loss: {state: 0.0, command: 0.0, model: bernoulli}
output: {dir: runs}
