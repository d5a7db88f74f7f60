# A two-link arm (docs/design.md §12) holds a pose against gravity with a 0.2 kg payload: each joint's DOb takes gravity and the coupling as its disturbance; joint 1 settles at 0.5 rad

name: arm-gravity-hold
about: "A two-link arm holds a pose against gravity: each joint's DOb takes the gravity and coupling torque as disturbance"
mode: lockstep
duration: 1.0
sample_time: 1.0e-3
robot:
  model: planar_2r
  gravity: 9.81
  substeps: 8
  links:
    - {length: 0.30, mass: 2.0, com: 0.15, inertia: 0.015}
    - {length: 0.25, mass: 1.0, com: 0.125, inertia: 0.005}
  payload: 0.2
axes:
  - plant: {inertia: 0.003, torque_constant: 1.0, initial: {position: 0.0}}
    controller:
      nominal_inertia: 0.2
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference: {type: step, amplitude: 0.0}
    expect:
      stable: true
      max_abs_error_after: {t: 0.5, max: 1.0e-5}   # 4.3e-6: the DOb holds the sag
      # the DOb's estimate is the gravity torque b1*g*cos q1 + b2*g*cos(q1+q2) = 7.9812 N*m (K_tau = 1)
      windows: [{signal: tau_dis_hat, stat: final, from: 0.9, min: 7.97, max: 7.99}]
  - plant: {inertia: 0.002, torque_constant: 1.0, initial: {position: 0.5}}
    controller:
      nominal_inertia: 0.04
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference: {type: step, amplitude: 0.5}
    expect:
      stable: true
      max_abs_error_after: {t: 0.5, max: 1.0e-5}
      windows: [{signal: tau_dis_hat, stat: final, from: 0.9, min: 1.50, max: 1.51}]   # b2*g*cos(0.5) = 1.5066
expect:
  diverged: false
  classification: decaying
