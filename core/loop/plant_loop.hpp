// The plant side of one sample period, shared by `doblab simulate` and the doblab-plant node so
// that both execute the same floating-point operations in the same order (bit-for-bit runs):
//   sample():   q[k], v[k] from the sensor at t_k, truth record of sample k, divergence check
//   fate():     seeded link decisions for state k and for the command answering it (lockstep)
//   command():  command k received (lockstep: within sample k); it takes effect at t_k + δ
//   advance():  integrate [t_k, t_{k+1}) with the ZoH pieces due in it, then k ← k + 1
// The plant-side faults of the timeline (docs/design.md §8) act here: link windows (delay_line.hpp),
// the position delay (position_delay.hpp), sensor faults (sensor_faults.hpp), load pulses (two load steps at t_from and t_to), plant
// parameter changes from their sample on, and the controller's down intervals (no answer).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "core/loop/command_timeline.hpp"
#include "core/loop/delay_line.hpp"
#include "core/model/position_delay.hpp"
#include "core/scenario/scenario.hpp"
#include "core/model/sensor.hpp"
#include "core/loop/sensor_faults.hpp"
#include "core/model/servo_plant.hpp"

namespace doblab {

struct PlantRecord {
  std::int64_t k = 0;
  double t = 0.0;
  double q = 0.0;
  double qdot = 0.0;
  double q_meas = 0.0;
  double v_meas = 0.0;
  double current_applied = 0.0;  // current in effect at t_k (after saturation)
  double tau_dis = 0.0;          // physical load + friction at t_k
};

enum class CommandOutcome { applied, lost_by_model, unexpected };

struct SampleFate {
  bool state_delivered = true;   // the state path delivers state k
  bool answered = true;          // a controller answers it (none crashed or frozen at k, §8)
  bool command_delivered = true;
  double loop_delay_samples = 0.0;  // state path + command path
};

class PlantLoop {
 public:
  explicit PlantLoop(const Scenario& s);

  std::int64_t k() const { return k_; }
  double t() const { return static_cast<double>(k_) * ts_; }
  bool finished() const { return k_ >= n_ || diverged_; }
  bool diverged() const { return diverged_; }

  Measurement sample();
  SampleFate fate();
  // Lockstep: accept command k (its delay comes from fate()). A command the link model lost, or
  // one that was never expected (never sent, already received, abandoned) is not applied.
  CommandOutcome command(std::int64_t k, double current);
  // Lockstep watchdog: give up waiting for the awaited command (the held current stays).
  void abandon_awaited();
  // Realtime: command k takes effect now, at `fraction` of the current interval.
  void command_now(std::int64_t k, double current, double fraction);
  // The command the current sample still awaits: the answer to state k (lockstep takes it in
  // within sample k; its delay only shifts when it takes effect).
  std::optional<std::int64_t> awaited_command() const;
  void advance();
  // A joint of a coupled plant (core/loop/arm_plant.hpp) advances in two steps instead: its
  // pieces of the current interval (consumes the commands due in it), then the state that the
  // coupled integration reached at t_{k+1}.
  const std::vector<ZohPiece>& take_pieces();
  void advance_to(const PlantState& next);
  // Watchdog: drop every pending command and hold zero current.
  void safe_state();

  const PlantRecord& record() const { return record_; }
  const PlantState& state() const { return state_; }
  const ServoPlant& plant() const { return plant_; }
  const std::vector<ZohPiece>& last_pieces() const { return pieces_; }
  std::int64_t stale_commands() const { return timeline_.stale_dropped(); }
  // Is a controller answering state k? (no controller crash/freeze at k, or a hot standby)
  bool controller_answers(std::int64_t k);

 private:
  void apply_parameter_changes();
  bool standby_;
  std::vector<std::pair<std::int64_t, std::int64_t>> controller_down_;
  std::size_t down_cursor_ = 0;
  std::vector<Fault> changes_;  // inertia/torque_constant/current_limit changes, by k
  std::size_t change_cursor_ = 0;
  double ts_;
  std::int64_t n_;
  double bound_;
  ServoPlant plant_;
  Sensor sensor_;
  PositionDelayLine position_delay_;
  double partial_q_;  // q(t_k − f·T_s) of the sample about to be taken (position_delay.hpp)
  SensorFaults sensor_faults_;
  DelayLine<> state_line_;    // simulated-time policy: δ enters the ZoH
  DelayLine<> command_line_;
  CommandTimeline timeline_;
  PlantState state_;
  PlantRecord record_;
  std::int64_t k_ = 0;
  bool diverged_ = false;
  struct Expected {
    double delay_samples = 0.0;  // loop delay
    bool lost = false;           // the link model drops this answer
  };
  std::map<std::int64_t, Expected> expected_;  // answers not yet received, by k
  std::vector<ZohPiece> pieces_;
};

}  // namespace doblab
