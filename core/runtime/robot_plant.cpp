#include "core/runtime/robot_plant.hpp"

#include <array>

#include "core/loop/link_model.hpp"
#include "core/scenario/config.hpp"

namespace doblab::runtime {

void require_runnable_robot(const Scenario& s, const std::string& what) {
  if (!s.robot) return;
  const std::string where = s.source_file + ": robot: (" + std::to_string(s.axes.size()) + " axes): " + what;
  if (s.mode == TimingMode::realtime &&
      (s.network.state_delay.nominal_samples() > 0.0 || LinkModel::of(s, FaultPath::state).impaired())) {
    throw ConfigError(where + ": network.state_delay: a realtime robot has no state-path delay or loss so far (the "
                              "command path takes them; docs/design.md §12)");
  }
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    if (s.axes[i].controller.standby) {
      throw ConfigError(where + ": axes[" + std::to_string(i) +
                        "].controller.standby: a hot standby is one axis's so far (docs/design.md §12)");
    }
  }
}

RobotPlant::RobotPlant(const Scenario& s, const std::vector<EventSink*>& events, bool simulated_time) {
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    Joint j;
    j.s = std::make_unique<Scenario>(axis_scenario(s, i));
    j.events = std::make_unique<AxisEvents>(*events.at(i), i);
    j.engine = std::make_unique<PlantEngine>(*j.s, *j.events, simulated_time, static_cast<std::uint32_t>(i));
    joints_.push_back(std::move(j));
  }
  if (s.robot->model == RobotModel::planar_2r) arm_ = std::make_unique<ArmPlant>(s);
}

bool RobotPlant::any_diverged() const {
  for (const Joint& j : joints_) {
    if (j.engine->diverged()) return true;
  }
  return false;
}

void RobotPlant::advance() {
  if (!arm_) {
    for (Joint& j : joints_) j.engine->advance();
    return;
  }
  PlantEngine& a = *joints_[0].engine;
  PlantEngine& b = *joints_[1].engine;
  const std::array<PlantState, 2> x{a.loop().state(), b.loop().state()};
  const std::array<const std::vector<ZohPiece>*, 2> pieces{&a.take_pieces(), &b.take_pieces()};
  const std::array<PlantState, 2> next = arm_->advance(a.k(), x, pieces);
  a.advance_to(next[0]);
  b.advance_to(next[1]);
}

}  // namespace doblab::runtime
