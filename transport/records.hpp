// Helpers for the record topics (telemetry, controller_status, event): batching and events.
#pragma once

#include <cstdint>
#include <string>

#include "doblab.h"
#include "doblabPubSubTypes.h"
#include "transport/clock.hpp"
#include "transport/endpoint.hpp"

namespace doblab::transport {

using StateWriter = Writer<msg::State, msg::StatePubSubType>;
using StateReader = Reader<msg::State, msg::StatePubSubType>;
using CommandWriter = Writer<msg::Command, msg::CommandPubSubType>;
using CommandReader = Reader<msg::Command, msg::CommandPubSubType>;
using TelemetryWriter = Writer<msg::Telemetry, msg::TelemetryPubSubType>;
using TelemetryReader = Reader<msg::Telemetry, msg::TelemetryPubSubType>;
using StatusWriter = Writer<msg::ControllerStatus, msg::ControllerStatusPubSubType>;
using StatusReader = Reader<msg::ControllerStatus, msg::ControllerStatusPubSubType>;
using EventWriter = Writer<msg::Event, msg::EventPubSubType>;
using EventReader = Reader<msg::Event, msg::EventPubSubType>;
using CheckpointWriter = Writer<msg::Checkpoint, msg::CheckpointPubSubType>;
using CheckpointReader = Reader<msg::Checkpoint, msg::CheckpointPubSubType>;
using SessionWriter = Writer<msg::Session, msg::SessionPubSubType>;
using SessionReader = Reader<msg::Session, msg::SessionPubSubType>;

inline void publish_event(EventWriter& w, std::uint32_t axis, const std::string& source, const std::string& kind,
                          std::int64_t k, const std::string& detail) {
  msg::Event e;
  e.axis(axis);
  e.k(k);
  e.stamp_ns(monotonic_ns());
  e.source(source);
  e.kind(kind);
  e.detail(detail);
  w.write(e);
}

// Collects per-sample records and publishes them `batch` at a time.
template <class Message, class Sample, class W>
class Batcher {
 public:
  Batcher(W& writer, std::uint32_t axis, int batch) : writer_(writer), batch_(batch) { msg_.axis(axis); }
  void add(const Sample& s) {
    if (msg_.samples().empty()) msg_.k(s.k());
    msg_.samples().push_back(s);
    if (static_cast<int>(msg_.samples().size()) >= batch_) flush();
  }
  void flush() {
    if (msg_.samples().empty()) return;
    msg_.stamp_ns(monotonic_ns());
    writer_.write(msg_);
    published_ += static_cast<std::int64_t>(msg_.samples().size());
    msg_.samples().clear();
  }
  std::int64_t published() const { return published_; }

 private:
  W& writer_;
  int batch_;
  Message msg_;
  std::int64_t published_ = 0;
};

}  // namespace doblab::transport
