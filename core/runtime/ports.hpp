// The engines' small port interfaces and the plain samples that cross them (DESIGN.md §1): the
// engines know nothing of DDS; a node adapts these to typed topics, `simulate` to function calls.
#pragma once

#include <cstdint>
#include <string>

namespace doblab::runtime {

inline constexpr std::uint32_t kAxis = 0;

// Telemetry flags (PlantSample.flags on the wire).
inline constexpr std::uint8_t kFlagDeadlineMiss = 1, kFlagWatchdog = 2, kFlagLate = 4, kFlagPeerLost = 8;
// Controller status flags (ControllerSample.flags).
inline constexpr std::uint8_t kFlagOverrun = 1, kFlagMissed = 2, kFlagResend = 4;

struct StateMsg {
  std::uint32_t axis = kAxis;
  std::int64_t k = 0;
  double t_k = 0.0;
  double q = 0.0;
  double v = 0.0;
  std::int64_t stamp_ns = 0;
};

struct CommandMsg {
  std::uint32_t axis = kAxis;
  std::int64_t k = 0;  // the state answered
  double current = 0.0;
  std::int64_t state_stamp_ns = 0;
  std::int64_t stamp_ns = 0;
};

// Events (faults, watchdog, rejections, end records) go out through a sink: DDS in a node,
// a file or nothing in `simulate`. `detail` is a small JSON object.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void event(const std::string& kind, std::int64_t k, const std::string& detail) = 0;
};

class NullEventSink : public EventSink {
 public:
  void event(const std::string&, std::int64_t, const std::string&) override {}
};

}  // namespace doblab::runtime
