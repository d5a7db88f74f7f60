// QoS per timing mode (docs/design.md §3, §4):
// - lockstep loop topics: keep-last 64 (at most a few in flight), reliable or (network.lockstep_qos,
//   the default) best-effort: the plant then resends state k when command k is late, and the
//   controller answers a resend idempotently from its recent commands;
// - realtime loop topics: best-effort, keep-last 1, deadline = watchdog_samples·T_s (see qos.cpp);
// - telemetry, controller_status: reliable, transient-local, keep-last record_history_depth(s)
//   batches (core/scenario/record_history.hpp): a restarted monitor gets what it missed while down; the
//   monitor only ever receives, so it cannot slow the loop;
// - event: reliable, transient-local, keep-last kEventHistory.
// All writers use XCDR1 so that other vendors can read the @final types.
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "core/scenario/scenario.hpp"

namespace doblab::transport {

eprosima::fastdds::dds::DataWriterQos loop_writer_qos(const Scenario& s);
eprosima::fastdds::dds::DataReaderQos loop_reader_qos(const Scenario& s);
// The same, from the mode alone (baselines): lockstep QoS as given by `lockstep`.
eprosima::fastdds::dds::DataWriterQos loop_writer_qos(TimingMode mode, double sample_time,
                                                      LockstepQos lockstep = LockstepQos::reliable);
eprosima::fastdds::dds::DataReaderQos loop_reader_qos(TimingMode mode, double sample_time,
                                                      LockstepQos lockstep = LockstepQos::reliable);
eprosima::fastdds::dds::DataWriterQos record_writer_qos(const Scenario& s);
eprosima::fastdds::dds::DataReaderQos record_reader_qos(const Scenario& s);
// Events: transient-local, bounded history (late joiners get the mode and the end records).
eprosima::fastdds::dds::DataWriterQos event_writer_qos(const Scenario& s);
eprosima::fastdds::dds::DataReaderQos event_reader_qos(const Scenario& s);
// Session announcements (default partition): reliable, transient-local, keep-last 1.
eprosima::fastdds::dds::DataWriterQos session_writer_qos();
eprosima::fastdds::dds::DataReaderQos session_reader_qos();
// Progress (session partition): best-effort, volatile, keep-last 1 (the next sample supersedes a
// lost one); a reader of several sessions' progress (an unkeyed topic) needs depth > 1.
eprosima::fastdds::dds::DataWriterQos progress_writer_qos();
eprosima::fastdds::dds::DataReaderQos progress_reader_qos(int depth = 1);
// doblab/command: the loop QoS, plus exclusive ownership with a hot standby (strength 20 for
// the primary, 10 for the standby) and a short writer liveliness lease.
eprosima::fastdds::dds::DataWriterQos command_writer_qos(const Scenario& s, bool standby);
eprosima::fastdds::dds::DataReaderQos command_reader_qos(const Scenario& s);
// Controller checkpoints (warm restart): reliable, transient-local, keep-last 1.
eprosima::fastdds::dds::DataWriterQos checkpoint_writer_qos();
eprosima::fastdds::dds::DataReaderQos checkpoint_reader_qos();

}  // namespace doblab::transport
