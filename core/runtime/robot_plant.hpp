// RobotPlant: the plant of several axes (docs/design.md §12), without DDS. One PlantEngine per
// joint (the single-axis engine, unchanged), each on its joint's scenario (axis_scenario) and
// with its axis, its events through AxisEvents. Per sample k every joint goes through its own
// begin_sample → commands → end_interval as one axis does; advance() then integrates them to
// t_k+1: the joints of an `independent` robot each with their own exact servo, the two joints of
// a `planar_2r` arm together over the pieces of both (core/loop/arm_plant.hpp). `simulate` and
// the plant node step the same object, which is why a lockstep run of a robot equals `simulate`.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "core/loop/arm_plant.hpp"
#include "core/runtime/axis_events.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::runtime {

// What runs a robot over DDS (doblab run, the nodes; docs/design.md §12): no hot standby, and in
// realtime no state-path delay or loss (the controller's delayed path is one axis's so far);
// else ConfigError naming `what` and the key. Nothing for a scenario without robot:.
void require_runnable_robot(const Scenario& s, const std::string& what);

class RobotPlant {
 public:
  // `events[i]`: where joint i's events go (one sink for all is fine: each names its axis).
  RobotPlant(const Scenario& s, const std::vector<EventSink*>& events, bool simulated_time);
  std::size_t size() const { return joints_.size(); }
  PlantEngine& joint(std::size_t i) { return *joints_[i].engine; }
  const PlantEngine& joint(std::size_t i) const { return *joints_[i].engine; }
  const Scenario& scenario(std::size_t i) const { return *joints_[i].s; }
  bool finished() const { return joints_[0].engine->finished(); }
  std::int64_t k() const { return joints_[0].engine->k(); }
  double t() const { return joints_[0].engine->t(); }
  bool any_diverged() const;
  // Every joint's interval k closed (end_interval): all of them to t_k+1.
  void advance();

 private:
  struct Joint {
    std::unique_ptr<Scenario> s;  // the engine keeps a reference
    std::unique_ptr<AxisEvents> events;
    std::unique_ptr<PlantEngine> engine;
  };
  std::vector<Joint> joints_;
  std::unique_ptr<ArmPlant> arm_;  // planar_2r
};

}  // namespace doblab::runtime
