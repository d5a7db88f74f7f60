// A reader listener that takes every sample in the DDS receive thread and stamps its arrival
// (CLOCK_MONOTONIC) at once, so that a periodic loop learns when each sample arrived, not when
// it looked. The loop collects them with take_all() once per period.
// Hand-off without a lock shared with the loop: the receive threads (UDP and SHM may be
// several) serialise among themselves on a producer mutex and push into a single-producer /
// single-consumer ring; the loop pops with atomics only. A full ring drops the newest sample
// and counts it (a flood cannot grow memory or stall the loop).
#pragma once

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <type_traits>
#include <vector>

#include "core/runtime/ports.hpp"
#include "core/base/spsc_ring.hpp"
#include "core/runtime/clock.hpp"
#include "transport/participant.hpp"
#include "transport/records.hpp"

namespace doblab::transport {

template <class Wire, class Msg = Wire>
class ArrivalInbox : public eprosima::fastdds::dds::DataReaderListener, public runtime::BatchInbox<Msg> {
 public:
  static constexpr std::size_t kCapacity = 1024;
  using Arrival = runtime::Arrival<Msg>;

  ArrivalInbox() : ring_(kCapacity) {}

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    std::lock_guard<std::mutex> producers(producer_mutex_);
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&scratch_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      arrival_.at_ns = monotonic_ns();
      if constexpr (std::is_same_v<Wire, Msg>) {
        arrival_.sample = scratch_;
      } else {
        arrival_.sample = from_wire(scratch_);
      }
      arrival_.writer = writer_prefix(info);
      if (!ring_.push(arrival_)) overflow_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  // Replaces `out` with everything that arrived since the last call (single consumer).
  void take_all(std::vector<Arrival>& out) override {
    out.clear();
    ring_.drain([&out](const Arrival& a) { out.push_back(a); });
  }

  std::int64_t overflow() const { return overflow_.load(std::memory_order_relaxed); }

 private:
  std::mutex producer_mutex_;
  Wire scratch_;
  Arrival arrival_;
  SpscRing<Arrival> ring_;
  std::atomic<std::int64_t> overflow_{0};
};

}  // namespace doblab::transport
