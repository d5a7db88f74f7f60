#include "core/runtime/controller_watch.hpp"

#include <nlohmann/json.hpp>

namespace doblab::runtime {

using nlohmann::json;

bool ControllerWatch::alive() {
  const bool alive = p_.controllers.any_alive();
  if (alive == alive_) return alive;
  alive_ = alive;
  p_.events.event(alive ? "peer_back" : "peer_lost", e_.k(),
                  json{{"peer", "controller"}, {"t", e_.t()},
                       {"why", alive ? "rediscovered" : "lease expired or participant removed"}}.dump());
  p_.log << "doblab-plant: controller " << (alive ? "back" : "lost (DDS lease expired)") << " at t=" << e_.t() << " s\n";
  return alive;
}

void ControllerWatch::applied_from(const WriterId& writer) {
  if (!commanders_.applied_from(writer)) return;
  p_.events.event("takeover", e_.k(),
                  json{{"t", e_.t()}, {"gap_samples", e_.stats().longest_gap},
                       {"gap_from_k", e_.stats().longest_gap_from}}.dump());
  p_.log << "doblab-plant: takeover: another controller's commands from t=" << e_.t() << " s\n";
}

}  // namespace doblab::runtime
