#include "core/runtime/simulator.hpp"

#include "core/runtime/controller_engine.hpp"
#include "core/runtime/plant_engine.hpp"

#include <memory>
#include <stdexcept>

namespace doblab {

// The same engines as the nodes, connected by function calls instead of DDS ports: a state
// goes straight to the controller engine and its command straight back to the plant engine,
// which applies the link model's fate exactly as the plant node does.
SimulationResult simulate(const Scenario& s, bool record, runtime::EventSink* plant_events,
                          runtime::EventSink* controller_events) {
  std::vector<SampleRecord> samples;
  if (!record) return simulate_streaming(s, nullptr, plant_events, controller_events);
  samples.reserve(static_cast<std::size_t>(s.samples()));
  SimulationResult r = simulate_streaming(
      s, [&samples](const SampleRecord& rec) { samples.push_back(rec); }, plant_events, controller_events);
  r.samples = std::move(samples);
  return r;
}

SampleRecord step_in_process(runtime::PlantEngine& plant, runtime::ControllerEngine& controller, ControllerOutput& last,
                             const runtime::PlantEngine::Sample& smp, SimulationResult& r) {
  SampleRecord rec;
  rec.state_delivered = smp.publish;
  rec.command_delivered = false;
  if (smp.publish) {
    const runtime::StateMsg st{plant.axis(), plant.k(), plant.t(), smp.m.q, smp.m.v, 0};
    const runtime::ControllerReply reply = controller.on_state(st, true, 0, [] { return std::int64_t{0}; });
    last = reply.record.out;
    rec.command_delivered = plant.offer(reply.command, true, 0) == runtime::Offer::applied;
    if (!rec.command_delivered) ++r.commands_lost;
  } else if (smp.state_delivered) {
    ++r.commands_lost;  // delivered to no controller (crashed or frozen)
  } else {
    ++r.states_lost;
  }
  plant.end_interval();
  return rec;
}

SimulationResult simulate_streaming(const Scenario& s, const SampleSink& sink, runtime::EventSink* plant_events,
                                    runtime::EventSink* controller_events) {
  if (s.robot) throw std::invalid_argument(s.source_file + ": robot: several axes run in simulate_robot (robot_simulator.hpp)");
  SimulationResult r;
  const bool record = static_cast<bool>(sink);
  runtime::NullEventSink none;
  runtime::EventSink& events = plant_events ? *plant_events : none;
  runtime::EventSink& c_events = controller_events ? *controller_events : none;
  runtime::PlantEngine plant(s, events, /*simulated_time=*/true);  // in either mode
  auto controller = std::make_unique<runtime::ControllerEngine>(s, c_events);
  std::vector<ProcessStep> restarts;
  for (const ProcessStep& p : s.faults.process_steps()) {
    if (p.action == ProcessAction::restart_cold && p.node == "controller") restarts.push_back(p);  // not the monitor's
  }
  std::size_t next_restart = 0;
  ControllerOutput last;
  while (!plant.finished()) {
    for (; next_restart < restarts.size() && restarts[next_restart].k <= plant.k(); ++next_restart) {
      controller = std::make_unique<runtime::ControllerEngine>(s, c_events);  // fresh memory
    }
    const runtime::PlantEngine::Sample smp = plant.begin_sample();
    SampleRecord rec;
    if (plant.diverged()) {
      r.diverged = true;
      r.t_diverge = plant.t();
      rec.plant = plant.loop().record();
      rec.controller = last;
      if (record) sink(rec);
      break;
    }
    rec = step_in_process(plant, *controller, last, smp, r);
    if (record) {
      rec.plant = plant.loop().record();
      rec.controller = last;
      sink(rec);
    }
    plant.advance();
  }
  return r;
}

}  // namespace doblab
