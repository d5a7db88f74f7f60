// The monitor's side of its own kill in lockstep (docs/faults.md, docs/topics.md): the plant
// holds at the kill's sample k with every sample before k delivered to the monitor and announces
// `fault_hold` {step, node: monitor, action: kill}; the monitor writes every row it holds a
// controller record for — a crashed controller's records exist nowhere else, so a restarted
// monitor could not get them again — and answers `fault_ready` {step, action} on doblab/event.
// The launcher kills it only then (after 5 s without it the run is marked not deterministic).
// A scenario that never kills the monitor in lockstep gives it no writer at all.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "session/session_link.hpp"
#include "transport/records.hpp"

namespace doblab::transport {

class MonitorHandoff {
 public:
  MonitorHandoff(Participant& p, const Scenario& s);
  // The monitor's own event writer, which its event reader matches too (0 or 1).
  int own_writers() const { return w_ ? 1 : 0; }
  // An event the monitor took: true when it is this monitor's own (skip it); a trusted plant's
  // fault_hold for a kill of the monitor is noted.
  bool own(const msg::Event& e, const eprosima::fastdds::dds::SampleInfo& info, TrustedWriters& plants);
  // After the record's flush: answers each noted hold once `rows_written()` (every controller
  // record received is in a row written to disk).
  void answer(const std::function<bool()>& rows_written);

 private:
  std::unique_ptr<EventWriter> w_;
  GuidPrefix self_;
  struct Hold {
    std::uint64_t step;
    std::int64_t k;
  };
  std::vector<Hold> holds_;
};

}  // namespace doblab::transport
