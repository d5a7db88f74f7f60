#include "transport/qos.hpp"

#include <algorithm>
#include <cmath>

#include "core/scenario/record_history.hpp"

namespace doblab::transport {

using namespace eprosima::fastdds::dds;

namespace {
Duration_t duration(double seconds) {
  const double whole = std::floor(seconds);
  return Duration_t(static_cast<int32_t>(whole), static_cast<uint32_t>(std::llround((seconds - whole) * 1e9)));
}

// The keyed topics (axis, docs/design.md §12) hold one instance per joint, each with its own
// history of `per_instance` samples: a writer its scenario's joints, a reader any axis the wire
// allows (0 to kMaxAxes − 1), so that samples of a stranger's other axes never take the slot of
// one of ours (the default limits allow 10 instances and 5000 samples in all).
template <class Q>
void per_axis_limits(Q& q, std::int32_t per_instance, std::int32_t instances) {
  q.resource_limits().max_instances = instances;
  q.resource_limits().max_samples_per_instance = per_instance;
  q.resource_limits().max_samples = per_instance * instances;
}

std::int32_t axes_of(const Scenario& s) { return static_cast<std::int32_t>(std::max<std::size_t>(1, s.axes.size())); }
constexpr auto kWireAxes = static_cast<std::int32_t>(kMaxAxes);

template <class Q>
void loop_common(Q& q, const Scenario& s) {
  if (s.mode == TimingMode::lockstep) {
    // With a hot standby both controllers must see every state (identical memory): reliable.
    const bool reliable = s.network.lockstep_qos == LockstepQos::reliable || s.controller.standby;
    q.reliability().kind = reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 64;
  } else {
    q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    // Deadline = the watchdog horizon, not T_s: a T_s deadline fires on every jittery sample and
    // its timer churn cost ~0.6 ms of CPU per sample here (measured), starving the loop itself.
    q.deadline().period = duration(s.sample_time * s.plant.watchdog_samples);
  }
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  // Data sharing off: a peer killed while it holds the shared segment's interprocess mutex makes
  // Fast DDS 2.9 abort the surviving reader ("Interprocess mutex timeout"); the SHM transport
  // survives a dead peer. The fault scenarios (--kill) need that.
  q.data_sharing().off();
}

// Record topics: reliable, transient-local, keep-last `record_history_depth` batches (see
// core/scenario/record_history.hpp): what a restarted monitor missed while down is still in the writers.
template <class Q>
void record_common(Q& q) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.data_sharing().off();
}
}  // namespace

DataWriterQos loop_writer_qos(const Scenario& s) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  loop_common(q, s);
  per_axis_limits(q, q.history().depth, axes_of(s));
  if (q.reliability().kind == RELIABLE_RELIABILITY_QOS) q.reliable_writer_qos().times.heartbeatPeriod = duration(0.01);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

DataReaderQos loop_reader_qos(const Scenario& s) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  loop_common(q, s);
  per_axis_limits(q, q.history().depth, kWireAxes);
  return q;
}

namespace {
Scenario mode_only(TimingMode mode, double ts, LockstepQos lockstep) {
  Scenario s;
  s.mode = mode;
  s.sample_time = ts;
  s.network.lockstep_qos = lockstep;
  return s;
}
}  // namespace

DataWriterQos loop_writer_qos(TimingMode mode, double ts, LockstepQos lockstep) {
  return loop_writer_qos(mode_only(mode, ts, lockstep));
}

DataReaderQos loop_reader_qos(TimingMode mode, double ts, LockstepQos lockstep) {
  return loop_reader_qos(mode_only(mode, ts, lockstep));
}

DataWriterQos record_writer_qos(const Scenario& s) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  record_common(q);
  const auto depth = static_cast<int32_t>(record_history_depth(s));
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  per_axis_limits(q, depth, axes_of(s));
  q.resource_limits().allocated_samples = std::min<int32_t>(64, depth);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(0.05);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

// The reader keeps all until taken (the monitor takes as they come); transient-local: it gets
// the writers' history when it joins.
DataReaderQos record_reader_qos(const Scenario&) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  record_common(q);
  q.history().kind = KEEP_ALL_HISTORY_QOS;
  per_axis_limits(q, static_cast<int32_t>(kMaxRecordHistory), kWireAxes);
  q.resource_limits().allocated_samples = 64;
  return q;
}

// Events: transient-local with a bounded history, so a late joiner (dashboard, restarted
// monitor) still gets the mode, the watchdog history and the end records.
DataWriterQos event_writer_qos(const Scenario&) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  record_common(q);
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = static_cast<int32_t>(kEventHistory);
  q.resource_limits().max_samples = static_cast<int32_t>(kEventHistory);
  q.resource_limits().max_samples_per_instance = static_cast<int32_t>(kEventHistory);
  q.resource_limits().allocated_samples = 64;
  q.reliable_writer_qos().times.heartbeatPeriod = duration(0.05);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

DataReaderQos event_reader_qos(const Scenario&) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  record_common(q);
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = static_cast<int32_t>(kEventHistory);
  q.resource_limits().max_samples = static_cast<int32_t>(kMaxRecordHistory);
  q.resource_limits().allocated_samples = 64;
  return q;
}

namespace {
// The latest sample only (keep-last 1), XCDR1 for other vendors, no data sharing.
DataWriterQos latest_only_writer_qos(ReliabilityQosPolicyKind reliability, DurabilityQosPolicyKind durability) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = reliability;
  q.durability().kind = durability;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.data_sharing().off();
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}
}  // namespace

// Session: the latest announcement of each plant, for late joiners too.
DataWriterQos session_writer_qos() {
  return latest_only_writer_qos(RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS);
}

DataReaderQos session_reader_qos() {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 64;  // unkeyed topic: one history for all writers (several sessions)
  q.data_sharing().off();
  return q;
}

DataWriterQos progress_writer_qos() {
  return latest_only_writer_qos(BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS);
}

DataReaderQos progress_reader_qos(int depth) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.data_sharing().off();
  return q;
}

DataWriterQos checkpoint_writer_qos() {
  DataWriterQos q = session_writer_qos();
  q.reliable_writer_qos().times.heartbeatPeriod = duration(0.01);
  return q;
}

DataReaderQos checkpoint_reader_qos() {
  DataReaderQos q = session_reader_qos();
  q.history().depth = 1;
  return q;
}

// Hot standby (docs/design.md §8): exclusive ownership of doblab/command; the reader takes the
// strongest alive writer's commands only. Liveliness AUTOMATIC with a 100 ms lease, asserted
// every 25 ms: a killed primary loses ownership about 0.1 s after its last assertion.
constexpr double kCommandLease = 0.1, kCommandAssert = 0.025;

DataWriterQos command_writer_qos(const Scenario& s, bool standby) {
  DataWriterQos q = loop_writer_qos(s);
  if (!s.controller.standby) return q;
  q.ownership().kind = EXCLUSIVE_OWNERSHIP_QOS;
  q.ownership_strength().value = standby ? 10 : 20;
  q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(kCommandLease);
  q.liveliness().announcement_period = duration(kCommandAssert);
  return q;
}

DataReaderQos command_reader_qos(const Scenario& s) {
  DataReaderQos q = loop_reader_qos(s);
  if (!s.controller.standby) return q;
  q.ownership().kind = EXCLUSIVE_OWNERSHIP_QOS;
  q.liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(kCommandLease);
  return q;
}

}  // namespace doblab::transport
