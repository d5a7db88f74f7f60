#include "core/runtime/robot_simulator.hpp"

#include <memory>

#include "core/runtime/controller_engine.hpp"
#include "core/runtime/robot_plant.hpp"
#include "core/runtime/simulator.hpp"

namespace doblab {

RobotSimulation simulate_robot(const Scenario& s, const AxisSampleSink& sink, runtime::EventSink* plant_events,
                               runtime::EventSink* controller_events) {
  runtime::NullEventSink none;
  runtime::EventSink& events = plant_events ? *plant_events : none;
  runtime::EventSink& c_events = controller_events ? *controller_events : none;
  const std::size_t n = s.axes.size();
  runtime::RobotPlant plant(s, std::vector<runtime::EventSink*>(n, &events), /*simulated_time=*/true);
  std::vector<std::unique_ptr<runtime::AxisEvents>> controller_sinks;
  std::vector<std::unique_ptr<runtime::ControllerEngine>> controllers;
  for (std::size_t i = 0; i < n; ++i) {
    controller_sinks.push_back(std::make_unique<runtime::AxisEvents>(c_events, i));
    controllers.push_back(
        std::make_unique<runtime::ControllerEngine>(plant.scenario(i), *controller_sinks.back(), static_cast<std::uint32_t>(i)));
  }
  std::vector<ControllerOutput> last(n);
  RobotSimulation out;
  out.axes.resize(n);
  std::vector<runtime::PlantEngine::Sample> smp(n);
  while (!plant.finished()) {
    for (std::size_t i = 0; i < n; ++i) smp[i] = plant.joint(i).begin_sample();
    const bool diverged = plant.any_diverged();
    for (std::size_t i = 0; i < n; ++i) {
      SampleRecord rec = diverged ? SampleRecord{} : step_in_process(plant.joint(i), *controllers[i], last[i], smp[i], out.axes[i]);
      rec.plant = plant.joint(i).loop().record();
      rec.controller = last[i];
      if (sink) sink(i, rec);
    }
    if (diverged) {
      out.diverged = true;
      out.t_diverge = plant.t();
      for (std::size_t i = 0; i < n; ++i) {
        out.axes[i].diverged = plant.joint(i).diverged();
        if (out.axes[i].diverged) out.axes[i].t_diverge = out.t_diverge;
      }
      break;
    }
    plant.advance();
  }
  return out;
}

}  // namespace doblab
