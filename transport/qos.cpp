#include "transport/qos.hpp"

#include <cmath>

namespace doblab::transport {

using namespace eprosima::fastdds::dds;

namespace {
Duration_t duration(double seconds) {
  const double whole = std::floor(seconds);
  return Duration_t(static_cast<int32_t>(whole), static_cast<uint32_t>(std::llround((seconds - whole) * 1e9)));
}

template <class Q>
void loop_common(Q& q, TimingMode mode, double ts) {
  if (mode == TimingMode::lockstep) {
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 64;
  } else {
    q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    q.deadline().period = duration(ts);
  }
  q.durability().kind = VOLATILE_DURABILITY_QOS;
}

template <class Q>
void record_common(Q& q) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.history().kind = KEEP_ALL_HISTORY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.resource_limits().max_samples = 100000;
  q.resource_limits().allocated_samples = 64;
}
}  // namespace

DataWriterQos loop_writer_qos(TimingMode mode, double ts) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  loop_common(q, mode, ts);
  if (mode == TimingMode::lockstep) q.reliable_writer_qos().times.heartbeatPeriod = duration(0.01);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

DataReaderQos loop_reader_qos(TimingMode mode, double ts) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  loop_common(q, mode, ts);
  return q;
}

DataWriterQos record_writer_qos() {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  record_common(q);
  q.reliable_writer_qos().times.heartbeatPeriod = duration(0.05);
  q.representation().m_value.clear();
  q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
  return q;
}

DataReaderQos record_reader_qos() {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  record_common(q);
  return q;
}

}  // namespace doblab::transport
