# Joint 0 of a two-link arm is stable folded and unstable stretched out (docs/design.md §12): its
# DOb's nominal inertia (0.007) is far below the arm's M_11, which grows from 0.10 (folded,
# q2 = pi) to 0.31 kg*m^2 (stretched, q2 = 0); alpha = J_mn/M_11 falls from 0.071 to 0.023, below
# the stable interval's lower end (0.0286 here). `doblab analyze` says "NOT stable over the
# workspace"; the run starts folded (stable), stretches joint 1 out with a min-jerk move, and joint
# 0 then grows.
name: arm-workspace-alpha
about: "Joint 0 is stable folded and unstable stretched out: the arm's inertia M_11(q2) moves alpha out of the stable interval as joint 1 extends"
mode: lockstep
duration: 6.0
sample_time: 1.0e-3
robot:
  model: planar_2r
  gravity: 0.0
  substeps: 8
  links:
    - {length: 0.30, mass: 2.0, com: 0.15, inertia: 0.015}
    - {length: 0.25, mass: 1.0, com: 0.125, inertia: 0.005}
  payload: 0.2
axes:
  - plant: {inertia: 0.003, torque_constant: 1.0, initial: {position: 0.0}}
    controller:
      nominal_inertia: 0.007
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference: {type: step, amplitude: 0.01, time: 0.1}
    expect:
      predicted: {workspace_stable: false}   # alpha leaves the stable interval stretched out
      classification: growing
      windows:
        - {signal: error, stat: max_abs, from: 0.3, to: 1.0, max: 0.02}   # folded: the step settles
        - {signal: error, stat: max_abs, from: 5.0, min: 0.1}            # stretched: it grows
  - plant: {inertia: 0.002, torque_constant: 1.0, initial: {position: 3.0}}
    controller:
      nominal_inertia: 0.04
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference:
        type: min_jerk
        waypoints: [{t: 0.5, position: 3.0}, {t: 1.5, position: 0.0}]
    expect:
      predicted: {workspace_stable: true}
expect:
  diverged: false
  classification: growing
