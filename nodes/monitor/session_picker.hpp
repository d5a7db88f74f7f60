// The live page's session picker (docs/design.md §9): the sessions announced on the
// domain (doblab/session, default partition) whose plant is alive, ours included, each with the
// URL of its monitor's page when one serves it — a monitor with --http names its participant
// "doblab-monitor http://ADDR:PORT/", which every participant learns at discovery.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "transport/participant.hpp"
#include "transport/records.hpp"
#include "session/session_link.hpp"

namespace doblab::monitor {

class SessionPicker {
 public:
  SessionPicker(transport::Participant& p, std::uint64_t ours, std::string our_url);
  // Takes every announcement: call every loop — the reader's keep-last history is shared by
  // every plant's frequent progress announcements (an unkeyed topic), so a slow take would lose
  // the quieter sessions.
  void drain();
  // [{run_id, name, mode, k, samples, host, state, watched, dashboard}…]
  nlohmann::json list() const;

 private:
  transport::Participant& p_;
  std::uint64_t ours_;
  std::string our_url_;
  transport::SessionReader reader_;
  transport::ProgressReader progress_r_;  // the other sessions' k (doblab/progress, every partition)
  transport::ProgressBook progress_;
  std::map<std::uint64_t, msg::Session> sessions_;
};

}  // namespace doblab::monitor
