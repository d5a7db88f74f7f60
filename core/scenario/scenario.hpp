// Scenario: the validated, resolved content of one scenario YAML file (docs/design.md §5).
// Plain structs, SI units. Every process of a run reads the same Scenario.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/model/delay_params.hpp"
#include "core/model/dob.hpp"
#include "core/model/pd.hpp"
#include "core/model/reference.hpp"
#include "core/model/plant_params.hpp"
#include "core/model/planar_2r.hpp"
#include "core/scenario/expectations.hpp"
#include "core/scenario/fault_timeline.hpp"
#include "core/scenario/security_config.hpp"

namespace doblab {

enum class TimingMode { lockstep, realtime };
enum class LossModel { bernoulli, gilbert_elliott };
enum class LatePolicy { apply_late, hold_previous };
// Lockstep loop-topic QoS: reliable, or best-effort with an idempotent resend by k on timeout.
enum class LockstepQos { best_effort, reliable };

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
  SecurityParams security;  // DDS Security (core/scenario/security_config.hpp)
};

// Which threads of the plant and the controller get SCHED_FIFO: `loop` only the thread that runs
// the loop (the plant's periodic loop, the controller's state listener), the DDS and bookkeeping
// threads stay SCHED_OTHER (as the bare baseline's periodic ping); `all` every thread of the
// process (set before the participant, which its threads inherit).
enum class FifoThreads { loop, all };

struct RealtimeParams {
  LatePolicy late_policy = LatePolicy::apply_late;
  bool try_fifo = true;   // SCHED_FIFO + mlockall when permitted
  int fifo_priority = 80;
  FifoThreads fifo_threads = FifoThreads::all;
  // The plant's loop sleeps until spin_us before each deadline, then spins on the clock to it
  // (0 = sleep to the deadline itself); [0, T_s/2], default min(20 µs, T_s/4): the timer's own
  // wake-up latency (≈ 20–40 µs here) leaves the loop (docs/performance.md, the A/B).
  double spin_us = 0.0;
  // CPU the plant's loop thread is pinned to (sched_setaffinity of that thread alone); -1 = none.
  int cpu = -1;
};

// Several axes (docs/design.md §12): `robot:` and one `axes:` entry per joint.
enum class RobotModel { planar_2r, independent };
// How `doblab run` starts the controllers of a robot: one process per joint (`--axes i` each), or
// one process serving every joint.
enum class ControllerProcesses { per_axis, one };
struct AxisParams {
  PlantParams plant;  // planar_2r: plant.inertia is the rotor inertia J_m,i of the joint's motor
  ControllerParams controller;
  Expectations expect;  // axes[i].expect: this joint's figures, windows and prediction
};
struct RobotParams {
  RobotModel model = RobotModel::independent;
  Planar2rParams arm;  // planar_2r: gravity, links, payload; arm.rotor = the axes' plant.inertia
  int substeps = 8;    // planar_2r: RK4 steps per sample (a piece of f·T_s gets ⌈substeps·f⌉)
  ControllerProcesses controller_processes = ControllerProcesses::per_axis;
  // The controller processes the plant waits for: one per joint, or one.
  std::size_t controller_count(std::size_t axes) const { return controller_processes == ControllerProcesses::one ? 1 : axes; }
};
inline constexpr std::size_t kMaxAxes = 64;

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
  Expectations expect;        // `expect:` (docs/design.md §8, core/scenario/expectations.hpp)
  std::string source_file;  // where it was loaded from (for messages)
  // With `robot:`, one entry per joint; `plant` and `controller` above are then axes[0]'s (a
  // reader of one axis sees the first joint). Without it, empty: the single axis above.
  std::optional<RobotParams> robot;
  std::vector<AxisParams> axes;

  std::int64_t samples() const;  // number of samples in `duration`
  // α = J_mn·K_τ/(J_m·K_τn)
  double alpha() const;
  // x = α·g·T_s
  double x() const { return alpha() * controller.dob_bandwidth * sample_time; }
};

// Joint i as a single-axis scenario: its plant and controller, the common keys. Joint 0 keeps the
// robot's faults so that its plant engine announces them as events; their effect (payload_change)
// is the coupled plant's (core/loop/arm_plant.hpp), the single-axis loop ignores the kind.
Scenario axis_scenario(const Scenario& s, std::size_t i);

const char* to_string(TimingMode);
const char* to_string(RobotModel);
const char* to_string(ControllerProcesses);
const char* to_string(DobVariant);
const char* to_string(DerivativeOn);
const char* to_string(VelocityFilter);
const char* to_string(ReferenceType);
const char* to_string(JitterDistribution);
const char* to_string(LossModel);
const char* to_string(LatePolicy);
const char* to_string(LockstepQos);

}  // namespace doblab
