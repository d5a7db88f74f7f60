// Helpers for the record topics (telemetry, controller_status, event): wire form and events.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "doblab.h"
#include "doblabPubSubTypes.h"
#include "core/runtime/controller_engine.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/clock.hpp"
#include "transport/topics.hpp"
#include "transport/endpoint.hpp"

namespace doblab::transport {

using StateWriter = StateTopic::Writer;
using StateReader = StateTopic::Reader;
using CommandWriter = CommandTopic::Writer;
using CommandReader = CommandTopic::Reader;
using TelemetryWriter = TelemetryTopic::Writer;
using TelemetryReader = TelemetryTopic::Reader;
using StatusWriter = ControllerStatusTopic::Writer;
using StatusReader = ControllerStatusTopic::Reader;
using EventWriter = EventTopic::Writer;
using EventReader = EventTopic::Reader;
using CheckpointWriter = CheckpointTopic::Writer;
using CheckpointReader = CheckpointTopic::Reader;
using SessionWriter = SessionTopic::Writer;
using SessionReader = SessionTopic::Reader;
using ProgressWriter = ProgressTopic::Writer;
using ProgressReader = ProgressTopic::Reader;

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

// One node's events about one joint (docs/design.md §12) on doblab/event, with its axis.
class AxisEventOut : public runtime::EventSink {
 public:
  AxisEventOut(EventWriter& w, std::uint32_t axis, std::string source) : w_(w), axis_(axis), source_(std::move(source)) {}
  void event(const std::string& kind, std::int64_t k, const std::string& detail) override {
    publish_event(w_, axis_, source_, kind, k, detail);
  }

 private:
  EventWriter& w_;
  std::uint32_t axis_;
  std::string source_;
};

// The loop samples on the wire and in the engines (core/runtime/ports.hpp).
inline runtime::StateMsg from_wire(const msg::State& s) { return {s.axis(), s.k(), s.t_k(), s.q(), s.v(), s.stamp_ns()}; }
inline runtime::CommandMsg from_wire(const msg::Command& c) {
  return {c.axis(), c.k(), c.current(), c.state_stamp_ns(), c.stamp_ns()};
}
inline void to_wire(const runtime::StateMsg& m, msg::State& s) {
  s.axis(m.axis);
  s.k(m.k);
  s.t_k(m.t_k);
  s.q(m.q);
  s.v(m.v);
  s.stamp_ns(m.stamp_ns);
}
inline void to_wire(const runtime::CommandMsg& m, msg::Command& c) {
  c.axis(m.axis);
  c.k(m.k);
  c.current(m.current);
  c.state_stamp_ns(m.state_stamp_ns);
  c.stamp_ns(m.stamp_ns);
}

// The wire form of the per-sample records (docs/topics.md).
inline msg::PlantSample to_sample(const runtime::TelemetryRecord& r) {
  msg::PlantSample p;
  p.k(r.plant.k);
  p.t(r.plant.t);
  p.q(r.plant.q);
  p.qdot(r.plant.qdot);
  p.q_meas(r.plant.q_meas);
  p.v_meas(r.plant.v_meas);
  p.current_applied(r.plant.current_applied);
  p.tau_dis(r.plant.tau_dis);
  p.command_latency_ns(r.command_latency_ns);
  p.period_error_ns(r.period_error_ns);
  p.flags(r.flags);
  return p;
}

inline msg::ControllerSample to_sample(const runtime::ControllerRecord& r) {
  msg::ControllerSample c;
  c.k(r.k);
  c.q_ref(r.out.q_ref);
  c.qdd_des(r.out.qdd_des);
  c.tau_hat(r.out.tau_hat);
  c.current(r.out.current);
  c.compute_ns(r.compute_ns);
  c.period_error_ns(r.period_error_ns);
  c.flags(r.flags);
  return c;
}

// ... and back (the monitor's side).
inline runtime::TelemetryRecord from_sample(const msg::PlantSample& p) {
  return {{p.k(), p.t(), p.q(), p.qdot(), p.q_meas(), p.v_meas(), p.current_applied(), p.tau_dis()},
          p.command_latency_ns(), p.period_error_ns(), p.flags()};
}

inline runtime::ControllerRecord from_sample(const msg::ControllerSample& c) {
  return {c.k(), {c.q_ref(), c.qdd_des(), c.tau_hat(), c.current()}, c.compute_ns(), c.period_error_ns(), c.flags()};
}

// The publish step of a runtime::BackgroundBatcher (its thread): one Message per group of
// records, stamped when it is written, k = its first sample's.
template <class Message, class Record, class W>
std::function<void(const std::vector<Record>&)> group_writer(W& writer, std::uint32_t axis) {
  auto m = std::make_shared<Message>();
  m->axis(axis);
  return [&writer, m](const std::vector<Record>& group) {
    m->samples().clear();
    for (const Record& r : group) m->samples().push_back(to_sample(r));
    m->k(m->samples().front().k());
    m->stamp_ns(monotonic_ns());
    writer.write(*m);
  };
}

}  // namespace doblab::transport
