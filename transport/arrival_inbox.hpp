// A reader listener that takes every sample in the DDS receive thread and stamps its arrival
// (CLOCK_MONOTONIC) at once, so that a periodic loop learns when each sample arrived, not when
// it looked. The loop collects them with take_all() once per period.
#pragma once

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <cstdint>
#include <mutex>
#include <vector>

#include "transport/clock.hpp"

namespace doblab::transport {

template <class T>
class ArrivalInbox : public eprosima::fastdds::dds::DataReaderListener {
 public:
  struct Arrival {
    T sample;
    std::int64_t at_ns;
  };

  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = monotonic_ns();
      std::lock_guard<std::mutex> lock(m_);
      items_.push_back({sample, now});
    }
  }

  // Replaces `out` with everything that arrived since the last call.
  void take_all(std::vector<Arrival>& out) {
    out.clear();
    std::lock_guard<std::mutex> lock(m_);
    out.swap(items_);
  }

 private:
  std::mutex m_;
  std::vector<Arrival> items_;
};

}  // namespace doblab::transport
