// What the plant notices about the session's controllers (docs/design.md §3, §8), as events:
//   presence: DDS's verdict (lease expired or participant removed; rediscovered). Each change
//             is one peer_lost / peer_back event {peer, t, why} and one log line.
//   takeover: the participant whose commands are applied changed once start-up had settled
//             (hot standby, takeover_watch.hpp): a takeover event {t, gap_samples, gap_from_k}.
#pragma once

#include "core/runtime/plant_engine.hpp"
#include "core/runtime/plant_ports.hpp"
#include "core/runtime/takeover_watch.hpp"

namespace doblab::runtime {

class ControllerWatch {
 public:
  ControllerWatch(const PlantEngine& e, PlantPorts& p) : e_(e), p_(p) {}
  // Is a controller alive now? A change since the last call is announced at the engine's k.
  bool alive();
  // A command of `writer` was accepted for the loop; announces a takeover.
  void applied_from(const WriterId& writer);

 private:
  const PlantEngine& e_;
  PlantPorts& p_;
  bool alive_ = true;
  TakeoverWatch<WriterId> commanders_;
};

}  // namespace doblab::runtime
