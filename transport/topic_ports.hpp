// The engines' ports (core/runtime/ports.hpp) over one row of the topic table
// (transport/topics.hpp): an outbox writes each engine sample in its wire form, an inbox takes
// them with their writer and arrival time. A node wires these to its drivers instead of
// converting samples itself.
#pragma once

#include "core/runtime/clock.hpp"
#include "core/runtime/ports.hpp"
#include "transport/records.hpp"
#include "transport/topics.hpp"

namespace doblab::transport {

template <class Row>
class TopicOutbox final : public runtime::Outbox<typename Row::Sample> {
 public:
  TopicOutbox(Participant& p, const eprosima::fastdds::dds::DataWriterQos& qos) : writer_(p, Row::name, qos) {}
  void publish(const typename Row::Sample& m) override {
    to_wire(m, wire_);
    writer_.write(wire_);
  }
  typename Row::Writer& writer() { return writer_; }
  const typename Row::Writer& writer() const { return writer_; }

 private:
  typename Row::Writer writer_;
  typename Row::Wire wire_;
};

// Lockstep: the reader's queue, one sample at a time (a realtime loop uses an ArrivalInbox as
// the reader's listener instead, which stamps arrivals in the DDS receive thread).
template <class Row>
class TopicInbox final : public runtime::Inbox<typename Row::Sample> {
 public:
  TopicInbox(Participant& p, const eprosima::fastdds::dds::DataReaderQos& qos,
             eprosima::fastdds::dds::DataReaderListener* listener = nullptr)
      : reader_(p, Row::name, qos, listener) {}
  bool take(runtime::Arrival<typename Row::Sample>& out) override {
    eprosima::fastdds::dds::SampleInfo info;
    if (!reader_.take(wire_, info)) return false;
    out = {from_wire(wire_), monotonic_ns(), writer_prefix(info)};
    return true;
  }
  bool wait(std::int64_t timeout_ns) override { return reader_.wait(std::chrono::nanoseconds(timeout_ns)); }
  typename Row::Reader& reader() { return reader_; }
  const typename Row::Reader& reader() const { return reader_; }

 private:
  typename Row::Reader reader_;
  typename Row::Wire wire_;
};

}  // namespace doblab::transport
