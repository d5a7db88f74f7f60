# malformed: plant is a number
name: fig6-regulation
mode: lockstep
duration: 1.0
sample_time: 1.0e-4
plant: 5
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
