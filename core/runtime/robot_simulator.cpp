#include "core/runtime/robot_simulator.hpp"

#include <memory>
#include <nlohmann/json.hpp>

#include "core/loop/arm_plant.hpp"
#include "core/runtime/controller_engine.hpp"
#include "core/runtime/plant_engine.hpp"

namespace doblab {

namespace {

// A joint's events name it: "axis": i in the detail (a JSON object; other text is wrapped). The
// robot's faults (payload_change, announced once, by joint 0) belong to no joint and name none.
class AxisEvents : public runtime::EventSink {
 public:
  AxisEvents(runtime::EventSink& to, std::size_t axis) : to_(to), axis_(axis) {}
  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    if (kind.rfind("fault", 0) == 0) {
      to_.event(kind, k, detail);
      return;
    }
    nlohmann::json j = nlohmann::json::parse(detail, nullptr, false);
    if (!j.is_object()) j = nlohmann::json{{"detail", detail}};
    j["axis"] = axis_;
    to_.event(kind, k, j.dump());
  }

 private:
  runtime::EventSink& to_;
  std::size_t axis_;
};

struct Joint {
  Scenario s;
  std::unique_ptr<AxisEvents> plant_events, controller_events;
  std::unique_ptr<runtime::PlantEngine> plant;
  std::unique_ptr<runtime::ControllerEngine> controller;
  ControllerOutput last;
};

// One joint's sample k after its begin_sample, up to the end of its interval, as
// simulate_streaming does for one axis.
SampleRecord step_joint(Joint& j, const runtime::PlantEngine::Sample& smp, SimulationResult& r) {
  SampleRecord rec;
  rec.state_delivered = smp.publish;
  rec.command_delivered = false;
  auto no_clock = [] { return std::int64_t{0}; };
  if (smp.publish) {
    const runtime::StateMsg st{runtime::kAxis, j.plant->k(), j.plant->t(), smp.m.q, smp.m.v, 0};
    const runtime::ControllerReply reply = j.controller->on_state(st, true, 0, no_clock);
    j.last = reply.record.out;
    rec.command_delivered = j.plant->offer(reply.command, true, 0) == runtime::Offer::applied;
    if (!rec.command_delivered) ++r.commands_lost;
  } else if (smp.state_delivered) {
    ++r.commands_lost;  // delivered to no controller (crashed or frozen)
  } else {
    ++r.states_lost;
  }
  j.plant->end_interval();
  return rec;
}

void advance_all(std::vector<Joint>& joints, ArmPlant* arm) {
  if (!arm) {
    for (Joint& j : joints) j.plant->advance();
    return;
  }
  const std::int64_t k = joints[0].plant->k();
  const std::array<PlantState, 2> x{joints[0].plant->loop().state(), joints[1].plant->loop().state()};
  const std::array<const std::vector<ZohPiece>*, 2> pieces{&joints[0].plant->take_pieces(), &joints[1].plant->take_pieces()};
  const std::array<PlantState, 2> next = arm->advance(k, x, pieces);
  for (std::size_t i = 0; i < 2; ++i) joints[i].plant->advance_to(next[i]);
}

}  // namespace

RobotSimulation simulate_robot(const Scenario& s, const AxisSampleSink& sink, runtime::EventSink* plant_events,
                               runtime::EventSink* controller_events) {
  runtime::NullEventSink none;
  runtime::EventSink& events = plant_events ? *plant_events : none;
  runtime::EventSink& c_events = controller_events ? *controller_events : none;
  std::vector<Joint> joints(s.axes.size());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    Joint& j = joints[i];
    j.s = axis_scenario(s, i);  // the engines keep references: joints never reallocate
    j.plant_events = std::make_unique<AxisEvents>(events, i);
    j.controller_events = std::make_unique<AxisEvents>(c_events, i);
    j.plant = std::make_unique<runtime::PlantEngine>(j.s, *j.plant_events, /*simulated_time=*/true);
    j.controller = std::make_unique<runtime::ControllerEngine>(j.s, *j.controller_events);
  }
  std::unique_ptr<ArmPlant> arm;
  if (s.robot->model == RobotModel::planar_2r) arm = std::make_unique<ArmPlant>(s);
  RobotSimulation out;
  out.axes.resize(joints.size());
  std::vector<runtime::PlantEngine::Sample> smp(joints.size());
  while (!joints[0].plant->finished()) {
    bool diverged = false;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      smp[i] = joints[i].plant->begin_sample();
      diverged = diverged || joints[i].plant->diverged();
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      SampleRecord rec = diverged ? SampleRecord{} : step_joint(joints[i], smp[i], out.axes[i]);
      rec.plant = joints[i].plant->loop().record();
      rec.controller = joints[i].last;
      if (sink) sink(i, rec);
    }
    if (diverged) {
      out.diverged = true;
      out.t_diverge = joints[0].plant->t();
      for (std::size_t i = 0; i < joints.size(); ++i) {
        out.axes[i].diverged = joints[i].plant->diverged();
        if (out.axes[i].diverged) out.axes[i].t_diverge = out.t_diverge;
      }
      break;
    }
    advance_all(joints, arm.get());
  }
  return out;
}

}  // namespace doblab
