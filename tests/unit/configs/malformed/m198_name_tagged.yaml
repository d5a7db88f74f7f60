# malformed: a tagged string: !!binary is not read as meant
name: !!binary ZmlnNg==
mode: lockstep
duration: 1.0
sample_time: 1.0e-4
plant:
  inertia: 0.003
  torque_constant: 0.25
  current_limit: null
  initial:
    position: 0.0
    velocity: 0.0
  disturbance:
    load_steps: [{time: 0.5, torque: 0.2}]
    sine:
      amplitude: 0.0
      frequency: 0.0
    friction:
      coulomb: 0.05
      coulomb_velocity: 0.01
      viscous: 0.002
  sensor:
    velocity_bandwidth: null
    velocity_noise_std: 0.0
    encoder_counts: null
    seed: 1
  watchdog_samples: 20
controller:
  alpha: 1.0
  nominal_torque_constant: 0.25
  dob:
    bandwidth: 1000.0
    variant: paper
  pd:
    kp: 1000.0
    kd: 25.0
    derivative_on: error
  reference:
    type: step
    amplitude: 1.0
    time: 0.0
network:
  domain: 0
  profile: loopback
  state_delay:
    samples: 0
    fraction: 0.0
  command_delay:
    samples: 0
    fraction: 0.0
  loss:
    state: 0.0
    command: 0.0
    model: bernoulli
realtime:
  fifo: true
output:
  dir: runs
