# Measure the waterbed (paper Fig. 4, Eq. 8): Fig. 5's loop (J_m = 0.003, K_tau = 0.25,
# g = 750 rad/s, K_P = 1000, K_D = 250, T_s = 1 ms) at alpha = 2/3, x = alpha*g*T_s = 0.5, with a
# multisine load of 14 log-spaced tones from 5 Hz to Nyquist (500 Hz), held per sample. The
# slowest closed-loop pole (0.99595) needs 5.1 s to decay 1e-9x: the last 2.8 s are measured.
#   doblab simulate config/paper/fig4_measured.yaml --out runs/fig4m
#   doblab analyze config/paper/fig4_measured.yaml --measured runs/fig4m --export runs/fig4m/plots
# --set controller.alpha=2 gives x = 1.5 (|S_i| peaks at 4 at Nyquist).
name: fig4-measured
mode: lockstep
duration: 8.0
sample_time: 1.0e-3
plant:
  inertia: 0.003
  torque_constant: 0.25
  initial: {position: 0.0, velocity: 0.0}
  disturbance:
    load_steps: []
    multisine: {amplitude: 0.01, base_frequency: 5.0, tones: 14, start: 0.0, phases: schroeder}
    friction: {coulomb: 0.0, coulomb_velocity: 0.01, viscous: 0.0}
  watchdog_samples: 20
controller:
  alpha: 0.6666666666666666
  nominal_torque_constant: 0.25
  dob: {bandwidth: 750.0, variant: paper}
  pd: {kp: 1000.0, kd: 250.0, derivative_on: error}
  reference: {type: step, amplitude: 0.0, time: 0.0}
network:
  domain: 0
  profile: loopback
output: {dir: runs}
