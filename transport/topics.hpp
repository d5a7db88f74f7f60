// Every topic of a doblab run, one row each (docs/topics.md for outside subscribers): its name
// (part of the interface), its IDL type (idl/doblab.idl, C++ by fastddsgen), where it lives (the
// run's partition doblab.<run id>, or the default partition), its QoS (the policies in
// transport/qos.hpp) and what its samples carry in the engines (the wire mapping, `to_wire` /
// `from_wire` / `to_sample` / `from_sample` in transport/records.hpp). Endpoints are made from a
// row: `StateTopic::Writer w(participant, StateTopic::name, StateTopic::writer_qos(s))`. A new
// topic is a new row (docs/architecture.md, "Where to add").
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "doblab.h"
#include "doblabPubSubTypes.h"
#include "core/runtime/controller_engine.hpp"
#include "core/runtime/plant_engine.hpp"
#include "core/runtime/ports.hpp"
#include "transport/endpoint.hpp"
#include "transport/qos.hpp"

namespace doblab::transport {

// Name, wire type, partition, and the endpoint types of one row.
template <class WireT, class PubSubT, Scope ScopeV>
struct TopicRow {
  using Wire = WireT;
  using PubSub = PubSubT;
  static constexpr Scope scope = ScopeV;
  using Writer = transport::Writer<Wire, PubSub>;
  using Reader = transport::Reader<Wire, PubSub>;
};

// Loop: the plant's state k (q, v at t_k) to the controller. Loop QoS (lockstep or realtime).
struct StateTopic : TopicRow<msg::State, msg::StatePubSubType, Scope::session> {
  static constexpr const char* name = "doblab/state";
  using Sample = runtime::StateMsg;
  static auto writer_qos(const Scenario& s) { return loop_writer_qos(s); }
  static auto reader_qos(const Scenario& s) { return loop_reader_qos(s); }
};

// Loop: the controller's current answering state k. Loop QoS, exclusive ownership (hot standby).
struct CommandTopic : TopicRow<msg::Command, msg::CommandPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/command";
  using Sample = runtime::CommandMsg;
  static auto writer_qos(const Scenario& s, bool standby) { return command_writer_qos(s, standby); }
  static auto reader_qos(const Scenario& s) { return command_reader_qos(s); }
};

// Record: the plant's samples in batches to the monitor. Reliable, transient-local.
struct TelemetryTopic : TopicRow<msg::Telemetry, msg::TelemetryPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/telemetry";
  using Sample = runtime::TelemetryRecord;  // per PlantSample of the batch
  static auto writer_qos(const Scenario& s) { return record_writer_qos(s); }
  static auto reader_qos(const Scenario& s) { return record_reader_qos(s); }
};

// Record: the controller's samples in batches to the monitor. Reliable, transient-local.
struct ControllerStatusTopic : TopicRow<msg::ControllerStatus, msg::ControllerStatusPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/controller_status";
  using Sample = runtime::ControllerRecord;  // per ControllerSample of the batch
  static auto writer_qos(const Scenario& s) { return record_writer_qos(s); }
  static auto reader_qos(const Scenario& s) { return record_reader_qos(s); }
};

// Events of every node (faults, watchdog, rejections, end records; `detail` a JSON object).
struct EventTopic : TopicRow<msg::Event, msg::EventPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/event";
  static auto writer_qos(const Scenario& s) { return event_writer_qos(s); }
  static auto reader_qos(const Scenario& s) { return event_reader_qos(s); }
};

// The plant's announcement of its session (default partition): run id, digest, canonical text.
struct SessionTopic : TopicRow<msg::Session, msg::SessionPubSubType, Scope::default_partition> {
  static constexpr const char* name = "doblab/session";
  static auto writer_qos() { return session_writer_qos(); }
  static auto reader_qos() { return session_reader_qos(); }
};

// The controller's checkpoint for a warm restart.
struct CheckpointTopic : TopicRow<msg::Checkpoint, msg::CheckpointPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/checkpoint";
  static auto writer_qos() { return checkpoint_writer_qos(); }
  static auto reader_qos() { return checkpoint_reader_qos(); }
};

// The plant's progress k (a few bytes, best-effort): the launcher times faults from it.
struct ProgressTopic : TopicRow<msg::Progress, msg::ProgressPubSubType, Scope::session> {
  static constexpr const char* name = "doblab/progress";
  static auto writer_qos() { return progress_writer_qos(); }
  static auto reader_qos(int depth = 1) { return progress_reader_qos(depth); }
};

}  // namespace doblab::transport
