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
faults: [{kind: sensor_bias, from: 0.166, to: 0.183, position: 0.01}, {kind: monitor_restart, at: 0.065}, {kind: monitor_crash, at: 0.022}, {kind: loss, from: 0.109, to: 0.151, path: command, rate: 0.2}, {kind: controller_crash, at: 0.123}]
