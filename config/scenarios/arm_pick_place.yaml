# A two-link arm (docs/design.md §12) moves min-jerk through waypoints, picks up a 0.5 kg payload at
# 1.0 s and puts it down at 2.5 s (q and qdot continuous at each change): the joints' DOb estimates
# step with the gravity and inertia of the load; analyze gives each joint's inertia range per
# payload phase and their union.
name: arm-pick-place
about: "Min-jerk pick and place with a two-link arm: a 0.5 kg payload is picked at 1.0 s and placed at 2.5 s; each joint's DOb takes the load's gravity and inertia"
mode: lockstep
duration: 3.5
sample_time: 1.0e-3
robot:
  model: planar_2r
  gravity: 9.81
  substeps: 8
  links:
    - {length: 0.30, mass: 2.0, com: 0.15, inertia: 0.015}
    - {length: 0.25, mass: 1.0, com: 0.125, inertia: 0.005}
  payload: 0.0
axes:
  - plant: {inertia: 0.003, torque_constant: 1.0, initial: {position: -0.6}}
    controller:
      nominal_inertia: 0.2
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference:
        type: min_jerk
        waypoints: [{t: 0.2, position: -0.6}, {t: 0.9, position: -1.0}, {t: 1.1, position: -1.0}, {t: 2.0, position: 0.4}, {t: 2.4, position: 0.4}, {t: 3.2, position: -0.6}]
    expect:
      # the pick at 1.0 s (q = (-1.0, 0.6)) adds m_p*g*(l1*cos q1 + l2*cos(q1+q2)) = 1.92 N*m to the estimate
      windows:
        - {signal: tau_dis_hat, stat: mean, from: 0.96, to: 1.0, min: 4.1, max: 4.4}
        - {signal: tau_dis_hat, stat: mean, from: 1.06, to: 1.1, min: 6.0, max: 6.4}
        - {signal: error, stat: max_abs, from: 0.0, min: 0.0, max: 0.03}
      max_abs_error_after: {t: 3.3, max: 0.006}
  - plant: {inertia: 0.002, torque_constant: 1.0, initial: {position: 1.2}}
    controller:
      nominal_inertia: 0.04
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference:
        type: min_jerk
        waypoints: [{t: 0.2, position: 1.2}, {t: 0.9, position: 0.6}, {t: 1.1, position: 0.6}, {t: 2.0, position: 1.5}, {t: 2.4, position: 1.5}, {t: 3.2, position: 1.2}]
    expect:
      # m_p*g*l2*cos(q1+q2) = 1.13 N*m more at the pick
      windows:
        - {signal: tau_dis_hat, stat: mean, from: 0.96, to: 1.0, min: 1.0, max: 1.2}
        - {signal: tau_dis_hat, stat: mean, from: 1.06, to: 1.1, min: 2.1, max: 2.4}
      max_abs_error_after: {t: 3.3, max: 0.002}
faults:
  - {kind: payload_change, at: 1.0, mass: 0.5}
  - {kind: payload_change, at: 2.5, mass: 0.0}
expect:
  diverged: false
  events: {fault: 2}
