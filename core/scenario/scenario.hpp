// Scenario: the validated, resolved content of one scenario YAML file (docs/design.md §5).
// Plain structs, SI units. Every process of a run reads the same Scenario.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/delay_params.hpp"
#include "core/expectations.hpp"
#include "core/fault_timeline.hpp"
#include "core/position_delay.hpp"
#include "core/security_config.hpp"

namespace doblab {

enum class TimingMode { lockstep, realtime };
enum class DobVariant { paper, time_aligned, off };
enum class DerivativeOn { error, measurement };
// Where the first-order velocity filter g_v/(s+g_v) is discretised (docs/design.md §2):
// `digital`: backward Euler on the velocity samples, in the controller;
// `analog`: the continuous filter acting on the true velocity, sampled exactly, in the plant.
enum class VelocityFilter { digital, analog };
enum class ReferenceType { step, smooth_step, sine, chirp };
enum class LossModel { bernoulli, gilbert_elliott };
enum class LatePolicy { apply_late, hold_previous };
// Lockstep loop-topic QoS: reliable, or best-effort with an idempotent resend by k on timeout.
enum class LockstepQos { best_effort, reliable };

struct LoadStep {
  double time = 0.0;    // s
  double torque = 0.0;  // N·m, added to the load from `time` on
};

struct SineLoad {
  double amplitude = 0.0;  // N·m
  double frequency = 0.0;  // Hz
};

// A multisine load for measuring sensitivities (analyze --measured, docs/analysis.md): tone m at
// m·f_0, each of amplitude A, held per sample (ZoH, like a load driven through an amplifier by
// the loop's clock), so the discrete loop sees exactly the sampled multisine:
//   τ_ms(t) = A·Σ_m cos(2π·m·(j mod N)/N + φ_m) on [t_j, t_j+1), t_j ≥ start; 0 before start,
//   N = 1/(f_0·T_s) samples per period, φ_m Schroeder phases (−π·i(i−1)/K for the i-th of K
//   tones) or 0; a tone at Nyquist (m = N/2) always has φ = 0.
struct MultisineLoad {
  double amplitude = 0.0;       // A, N·m per tone; 0 = off
  double base_frequency = 0.0;  // f_0, Hz (the period 1/f_0 is a whole number of samples)
  std::vector<int> harmonics;   // m, ascending, 1 ≤ m ≤ N/2
  double start = 0.0;           // s
  bool schroeder = true;        // phases: schroeder | zero
  // resolved by the config reader
  std::int64_t period_samples = 0;  // N
  double sample_time = 0.0;         // T_s
  std::vector<double> phases;       // φ_m, one per harmonic
  bool active() const { return amplitude != 0.0 && !harmonics.empty(); }
};

struct Friction {
  double coulomb = 0.0;           // F_c, N·m
  double coulomb_velocity = 0.01; // v_s in tanh(q̇/v_s), rad/s
  double viscous = 0.0;           // b, N·m·s/rad
};

struct DisturbanceParams {
  std::vector<LoadStep> load_steps;
  SineLoad sine;
  MultisineLoad multisine;
  Friction friction;
};

struct SensorParams {
  std::optional<double> velocity_bandwidth;  // g_v, rad/s; nullopt = ideal velocity
  VelocityFilter velocity_filter = VelocityFilter::digital;
  double velocity_noise_std = 0.0;           // rad/s
  std::optional<std::int64_t> encoder_counts;  // counts per revolution
  std::uint64_t seed = 1;
  PositionDelayParams position_delay;          // q to the controller is q(t_k − (d+f)·T_s)
};

struct PlantParams {
  double inertia = 0.003;          // J_m
  double torque_constant = 0.25;   // K_τ
  std::optional<double> current_limit;
  double initial_position = 0.0;
  double initial_velocity = 0.0;
  DisturbanceParams disturbance;
  SensorParams sensor;
  int watchdog_samples = 20;
  int substeps = 8;  // minimum RK4 sub-steps per sample when friction or sine load is present
};

struct ReferenceParams {
  ReferenceType type = ReferenceType::step;
  double amplitude = 1.0;  // rad
  double time = 0.0;       // s, start of step / smooth_step / chirp
  double frequency = 1.0;  // Hz (sine)
  double duration = 0.1;   // s (smooth_step rise time, chirp sweep time)
  double f0 = 0.1;         // Hz (chirp start)
  double f1 = 10.0;        // Hz (chirp end)
};

struct ControllerParams {
  double nominal_inertia = 0.003;         // J_mn (resolved from `alpha` when given)
  double nominal_torque_constant = 0.25;  // K_τn
  double dob_bandwidth = 1000.0;          // g_DOb, rad/s
  DobVariant dob_variant = DobVariant::paper;
  double kp = 1000.0;
  double kd = 25.0;
  DerivativeOn derivative_on = DerivativeOn::error;
  ReferenceParams reference;
  // A hot-standby second controller (DDS exclusive ownership on doblab/command, docs/design.md §8).
  bool standby = false;
};

struct LossParams {
  double state = 0.0;    // loss probability per sample
  double command = 0.0;
  LossModel model = LossModel::bernoulli;
  double burst_length = 4.0;  // mean burst length in samples (gilbert_elliott)
  std::uint64_t seed = 7;
};

struct NetworkParams {
  int domain = 0;
  std::string profile = "loopback";  // loopback | path to a Fast DDS XML profile
  DelayParams state_delay;
  DelayParams command_delay;
  LossParams loss;
  int telemetry_batch = 100;  // samples per telemetry/controller_status message
  LockstepQos lockstep_qos = LockstepQos::best_effort;
  SecurityParams security;  // DDS Security (core/security_config.hpp)
};

struct RealtimeParams {
  LatePolicy late_policy = LatePolicy::apply_late;
  bool try_fifo = true;   // SCHED_FIFO + mlockall when permitted
  int fifo_priority = 80;
};

struct Scenario {
  std::string name = "unnamed";
  TimingMode mode = TimingMode::lockstep;
  double duration = 1.0;      // s
  double sample_time = 1e-4;  // T_s
  double divergence_bound = 1e3;  // |q| beyond this stops the run, rad
  PlantParams plant;
  ControllerParams controller;
  NetworkParams network;
  RealtimeParams realtime;
  std::string output_dir = "runs";
  int output_precision = 17;  // significant digits in the CSV files (17 = round-trip exact)
  std::string about;          // one line: what the scenario shows (scenario library)
  FaultTimeline faults;       // `faults:` (docs/design.md §8)
  Expectations expect;        // `expect:` (docs/design.md §8, core/expectations.hpp)
  std::string source_file;  // where it was loaded from (for messages)

  std::int64_t samples() const;  // number of samples in `duration`
  // α = J_mn·K_τ/(J_m·K_τn)
  double alpha() const;
  // x = α·g·T_s
  double x() const { return alpha() * controller.dob_bandwidth * sample_time; }
};

const char* to_string(TimingMode);
const char* to_string(DobVariant);
const char* to_string(DerivativeOn);
const char* to_string(VelocityFilter);
const char* to_string(ReferenceType);
const char* to_string(JitterDistribution);
const char* to_string(LossModel);
const char* to_string(LatePolicy);
const char* to_string(LockstepQos);

}  // namespace doblab
