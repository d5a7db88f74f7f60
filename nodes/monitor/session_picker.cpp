#include "nodes/monitor/session_picker.hpp"

#include "core/scenario/session.hpp"
#include "transport/qos.hpp"

namespace doblab::monitor {

using nlohmann::json;

SessionPicker::SessionPicker(transport::Participant& p, std::uint64_t ours, std::string our_url)
    : p_(p),
      ours_(ours),
      our_url_(std::move(our_url)),
      reader_(p, transport::SessionTopic::name, transport::SessionTopic::reader_qos(), nullptr,
              transport::Scope::default_partition),
      progress_r_(p, transport::ProgressTopic::name, transport::ProgressTopic::reader_qos(64), nullptr,
                  transport::Scope::every_session) {}

void SessionPicker::drain() {
  msg::Session a;
  while (reader_.take(a)) sessions_[a.run_id()] = a;
  progress_.take(p_, progress_r_);
}

json SessionPicker::list() const {
  std::map<std::uint64_t, std::string> pages{{ours_, our_url_}};
  const std::string name = "doblab-monitor ";
  for (const auto& peer : p_.peers().snapshot()) {
    if (peer.alive && peer.tag && peer.tag->role == "monitor" && peer.name.rfind(name + "http", 0) == 0) {
      pages.emplace(peer.tag->run_id, peer.name.substr(name.size()));
    }
  }
  json out = json::array();
  for (const auto& [run, x] : sessions_) {
    const bool watched = run == ours_;
    if (!watched && (x.state() == "finished" || p_.peers().alive_members("plant", run) == 0)) continue;
    const auto page = pages.find(run);
    out.push_back(json{{"run_id", runtime::run_id_text(run)}, {"name", x.name()}, {"mode", x.mode()}, {"k", progress_.k_of(p_, x)},
                       {"samples", x.samples()}, {"host", x.host()}, {"state", x.state()}, {"watched", watched},
                       {"dashboard", page == pages.end() ? json(nullptr) : json(page->second)}});
  }
  return out;
}

}  // namespace doblab::monitor
