// A joint's events name it (docs/design.md §12): AxisEvents forwards each event with "axis": i
// added to its JSON detail (other text is wrapped as {"detail": …}). The robot's faults
// (payload_change, announced once by joint 0) belong to no joint and pass unchanged.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "core/runtime/ports.hpp"

namespace doblab::runtime {

class AxisEvents : public EventSink {
 public:
  AxisEvents(EventSink& to, std::size_t axis) : to_(to), axis_(axis) {}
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
  EventSink& to_;
  std::size_t axis_;
};

}  // namespace doblab::runtime
