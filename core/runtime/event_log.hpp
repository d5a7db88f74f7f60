// events.jsonl (docs/design.md §6): one JSON object per line, {k, stamp_ns, source, kind, detail},
// the same lines the monitor writes from doblab/event. `doblab simulate` writes it through one
// EventLog per engine (source "plant" / "controller"), with stamp_ns 0 (simulated time only).
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "core/runtime/ports.hpp"

namespace doblab::runtime {

// The longest events.jsonl line a reader takes (an event's detail is a small JSON object).
inline constexpr std::size_t kMaxEventLine = 1024 * 1024;

inline nlohmann::json event_line(std::int64_t k, std::int64_t stamp_ns, const std::string& source,
                                 const std::string& kind, const std::string& detail) {
  nlohmann::json j{{"k", k}, {"stamp_ns", stamp_ns}, {"source", source}, {"kind", kind}};
  nlohmann::json d = nlohmann::json::parse(detail, nullptr, false);
  j["detail"] = d.is_discarded() ? nlohmann::json(detail) : d;
  return j;
}

class EventLog : public EventSink {
 public:
  EventLog(std::ostream& out, std::string source) : out_(out), source_(std::move(source)) {}
  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    out_ << event_line(k, 0, source_, kind, detail).dump() << "\n";
    ++count_;
  }
  std::int64_t count() const { return count_; }

 private:
  std::ostream& out_;
  std::string source_;
  std::int64_t count_ = 0;
};

}  // namespace doblab::runtime
