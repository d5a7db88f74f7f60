# Six independent servos (docs/design.md §12, robot.model: independent), each with its own DOb and
# PD at one sample time: different rotor inertias, nominal models and moves, one with Coulomb
# friction, one with a load step, one a step with the PD's derivative on the measurement. Each axis is today's exact single-axis servo; trajectory.csv
# has an axis column and summary.json one entry per axis.
name: six-axis-independent
about: "Six uncoupled servos at 2 kHz, each with its own DOb and PD: smooth steps, a frictional axis, a load step and a step with the derivative on the measurement; each axis is the single-axis loop"
mode: lockstep
duration: 0.5
sample_time: 5.0e-4
robot:
  model: independent
axes:
  - plant: {inertia: 0.003, torque_constant: 0.25}
    controller: {alpha: 1.0, nominal_torque_constant: 0.25, dob: {bandwidth: 500.0}, pd: {kp: 900.0, kd: 60.0}, reference: {type: smooth_step, amplitude: 0.5, time: 0.05, duration: 0.05}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
  - plant: {inertia: 0.005, torque_constant: 0.25}
    controller: {alpha: 0.8, nominal_torque_constant: 0.25, dob: {bandwidth: 500.0}, pd: {kp: 900.0, kd: 60.0}, reference: {type: smooth_step, amplitude: -0.3, time: 0.1, duration: 0.05}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
  - plant: {inertia: 0.008, torque_constant: 0.4, disturbance: {friction: {coulomb: 0.05, coulomb_velocity: 0.01}}}
    controller: {alpha: 1.2, nominal_torque_constant: 0.4, dob: {bandwidth: 400.0}, pd: {kp: 900.0, kd: 60.0}, reference: {type: smooth_step, amplitude: 1.0, time: 0.05, duration: 0.1}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
  - plant: {inertia: 0.012, torque_constant: 0.4, disturbance: {load_steps: [{time: 0.3, torque: 0.2}]}}
    controller: {alpha: 1.0, nominal_torque_constant: 0.4, dob: {bandwidth: 400.0}, pd: {kp: 900.0, kd: 60.0}, reference: {type: smooth_step, amplitude: 0.2, time: 0.05, duration: 0.05}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
  - plant: {inertia: 0.02, torque_constant: 0.5}
    controller: {alpha: 1.5, nominal_torque_constant: 0.5, dob: {bandwidth: 300.0}, pd: {kp: 900.0, kd: 60.0}, reference: {type: smooth_step, amplitude: 0.8, time: 0.15, duration: 0.1}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
  - plant: {inertia: 0.004, torque_constant: 0.25}
    controller: {alpha: 0.6, nominal_torque_constant: 0.25, dob: {bandwidth: 500.0}, pd: {kp: 900.0, kd: 60.0, derivative_on: measurement}, reference: {type: step, amplitude: 0.1, time: 0.2}}
    expect: {stable: true, max_abs_error_after: {t: 0.45, max: 0.005}}
expect:
  diverged: false
  classification: decaying
