# The built-in base of `doblab check --chaos` (core/chaos_timeline.hpp): Fig. 6-like
# regulation at T_s = 1 ms for 0.4 s with a load step; each timeline adds `faults:`.
name: chaos
mode: lockstep
duration: 0.4
sample_time: 1.0e-3
plant: {inertia: 0.003, torque_constant: 0.25, watchdog_samples: 20,
        disturbance: {load_steps: [{time: 0.05, torque: 0.2}]}}
controller: {nominal_inertia: 0.003, nominal_torque_constant: 0.25, dob: {bandwidth: 100},
             pd: {kp: 100, kd: 20}}
faults: [{kind: torque_constant_change, at: 0.288, torque_constant: 0.3125}, {kind: loss, from: 0.243, to: 0.249, path: both, rate: 0.2}, {kind: sensor_noise, from: 0.16, to: 0.181, velocity_std: 0.2}, {kind: inertia_change, at: 0.338, inertia: 0.0045000000000000005}, {kind: controller_freeze, from: 0.055, to: 0.108}]
