// RobotRealtimeDriver: the plant's realtime loop for several axes (docs/design.md §12) over its
// ports, without DDS: plant_realtime_driver.hpp's period with one state, one command path and one
// deadline per joint. Period j has the absolute deadline d_j = t0 + j·T_s; per period:
//   sleep until d_j (realtime.spin_us as for one axis), wake w_j; w_j − d_j > T_s counts an
//   overrun on every joint;
//   j > 0: each arrived command enters the command-path DelayLine of the joint its axis names
//          (one outside the robot goes to joint 0, which rejects it: wrong_axis); each joint
//          applies those effective before d_j in interval j−1 (apply_realtime), then the robot
//          advances (robot_plant.hpp: the coupled arm integrates both joints together);
//   every joint's state j goes out stamped d_j, then the telemetry records of j−1.
// A joint whose command misses its deadline counts a miss on that joint alone. The loop
// allocates nothing per period. run() returns 0 at the end (or divergence), 130 on a stop.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/loop/delay_line.hpp"
#include "core/runtime/robot_lockstep_driver.hpp"

namespace doblab::runtime {

class RobotRealtimeDriver {
 public:
  static constexpr std::int64_t kStartDelayNs = 20'000'000;
  static constexpr std::size_t kBatch = 1024;

  RobotRealtimeDriver(const Scenario& s, RobotPlant& robot, RobotPlantPorts& p, BatchInbox<CommandMsg>& commands);
  int run();

 private:
  struct Joint {
    std::unique_ptr<DelayLine<PlantEngine::Arrival>> line;  // the joint's command path
    std::vector<PlantEngine::Arrival> pending;
    TelemetryRecord last;
  };
  void admit_arrivals();
  void close_intervals(std::int64_t from_ns, std::int64_t deadline);
  void publish_states(std::int64_t deadline);

  RobotPlant& robot_;
  RobotPlantPorts& p_;
  BatchInbox<CommandMsg>& commands_;
  const std::int64_t ts_ns_;
  const std::int64_t spin_ns_;
  std::vector<Joint> joints_;
  std::vector<PlantEngine::Sample> samples_;  // this period's, per joint
  std::vector<Arrival<CommandMsg>> batch_;
  DelayLine<PlantEngine::Arrival>::Held due_;
  bool alive_ = true;
};

}  // namespace doblab::runtime
