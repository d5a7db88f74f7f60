# The arm of config/scenarios/arm_gravity_hold.yaml for 30 samples, without expectations, with a
# payload change at sample 12: the unit tests of the robot's drivers and monitor.
name: arm-short
mode: lockstep
duration: 0.03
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
  - plant: {inertia: 0.002, torque_constant: 1.0, initial: {position: 0.5}}
    controller:
      nominal_inertia: 0.04
      nominal_torque_constant: 1.0
      dob: {bandwidth: 300.0}
      pd: {kp: 400.0, kd: 40.0}
      reference: {type: step, amplitude: 0.5}
faults:
  - {kind: payload_change, at: 0.012, mass: 0.5}
