#include "core/simulator.hpp"

namespace doblab {

SimulationResult simulate(const Scenario& s, bool record) {
  SimulationResult r;
  if (record) r.samples.reserve(static_cast<std::size_t>(s.samples()));
  PlantLoop loop(s);
  const ControllerConfig cc = ControllerConfig::from(s);
  ControllerState cs;
  ControllerOutput last;
  while (!loop.finished()) {
    const Measurement m = loop.sample();
    SampleRecord rec;
    if (loop.diverged()) {
      r.diverged = true;
      r.t_diverge = loop.t();
      rec.plant = loop.record();
      rec.controller = last;
      if (record) r.samples.push_back(rec);
      break;
    }
    const SampleFate f = loop.fate();
    if (f.state_delivered) {
      last = controller_step(cc, cs, loop.k(), m.q, m.v);
      if (f.command_delivered) {
        loop.command(loop.k(), last.current);
      } else {
        ++r.commands_lost;
      }
    } else {
      ++r.states_lost;
    }
    if (record) {
      rec.plant = loop.record();
      rec.controller = last;
      rec.state_delivered = f.state_delivered;
      rec.command_delivered = f.command_delivered;
      r.samples.push_back(rec);
    }
    loop.advance();
  }
  return r;
}

}  // namespace doblab
