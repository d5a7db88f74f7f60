// MonitorEngine (core/runtime/monitor_engine.hpp), RunRecord (run_record.hpp) and the record
// history depth (core/scenario/record_history.hpp): the k-join, duplicates, gaps, foreign samples,
// completeness, and a resumed record that equals an unbroken one byte for byte.
#include <gtest/gtest.h>

#include <sys/mount.h>

#include <cmath>
#include <fstream>

#include "core/scenario/record_history.hpp"
#include "core/rundir/run_output.hpp"
#include "core/runtime/monitor_engine.hpp"
#include "core/runtime/run_record.hpp"
#include "tests/unit/test_memory.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::runtime;
using nlohmann::json;

namespace {

Scenario scenario(double duration = 0.1, int batch = 10) {
  Scenario s;
  s.duration = duration;  // T_s = 1e-4: 1000 samples
  s.network.telemetry_batch = batch;
  return s;
}

TelemetryRecord plant(std::int64_t k) {
  TelemetryRecord p;
  p.plant.k = k;
  p.plant.t = 1e-4 * static_cast<double>(k);
  p.plant.q = 0.001 * static_cast<double>(k);
  p.plant.qdot = 0.25;
  p.plant.current_applied = -0.5 * static_cast<double>(k);
  p.plant.tau_dis = 0.1;
  p.plant.q_meas = p.plant.q + 1e-6;
  p.plant.v_meas = 0.2;
  p.command_latency_ns = 1000 * (k % 10 + 1);  // 1 … 10 µs
  p.period_error_ns = 0;
  p.flags = k % 100 == 7 ? kFlagDeadlineMiss : 0;
  return p;
}

ControllerRecord controller(std::int64_t k) {
  ControllerRecord c;
  c.k = k;
  c.out = ControllerOutput{1.0 + static_cast<double>(k), -3.0, 0.5 * static_cast<double>(k), 2.0 * static_cast<double>(k)};
  c.compute_ns = 2000;
  return c;
}

std::vector<TelemetryRecord> plants(std::int64_t from, std::int64_t to) {
  std::vector<TelemetryRecord> v;
  for (std::int64_t k = from; k < to; ++k) v.push_back(plant(k));
  return v;
}
std::vector<ControllerRecord> controllers(std::int64_t from, std::int64_t to) {
  std::vector<ControllerRecord> v;
  for (std::int64_t k = from; k < to; ++k) v.push_back(controller(k));
  return v;
}

struct Rows : RowSink {
  std::vector<JoinedSample> rows;
  std::vector<json> events;
  void row(const JoinedSample& s) override { rows.push_back(s); }
  void event(const json& e) override { events.push_back(e); }
};

EventRecord end_event(const std::string& source, const json& detail, std::int64_t stamp = 5) {
  return EventRecord{1000, stamp, source, "end", detail.dump()};
}

}  // namespace

TEST(MonitorEngine, JoinsPlantAndControllerByKWhateverTheArrivalOrder) {
  const Scenario s = scenario();
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  e.controller_status(0, controllers(0, 10), true);  // the controller's first batch first
  e.telemetry(0, plants(10, 20), true);              // a later plant batch before the first one
  e.poll();
  EXPECT_TRUE(out.rows.empty());  // k = 0 has not come: nothing may leave out of order
  e.telemetry(0, plants(0, 10), true);
  e.poll();
  EXPECT_EQ(out.rows.size(), 10u);  // k = 10: its controller half may still come, wait
  e.controller_status(0, controllers(10, 20), true);
  e.poll();
  ASSERT_EQ(out.rows.size(), 20u);
  for (std::int64_t k = 0; k < 20; ++k) {
    const auto& r = out.rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(r.row.k, k);
    EXPECT_EQ(r.row.q, 0.001 * static_cast<double>(k));
    EXPECT_EQ(r.row.q_ref, 1.0 + static_cast<double>(k));
    EXPECT_EQ(r.row.current, 2.0 * static_cast<double>(k));
    EXPECT_EQ(r.row.tau_dis_hat, 0.5 * static_cast<double>(k));
    EXPECT_EQ(r.row.qdd_des, -3.0);
    EXPECT_EQ(r.row.current_applied, -0.5 * static_cast<double>(k));
    EXPECT_TRUE(r.has_controller);
  }
  EXPECT_EQ(e.rows_written(), 20);
}

TEST(MonitorEngine, AMissingControllerHalfHoldsThePreviousCommandOnceTheControllerPassedIt) {
  const Scenario s = scenario();
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  e.telemetry(0, plants(0, 6), true);
  e.controller_status(0, {controller(0), controller(1), controller(2)}, true);  // no answer to k = 3
  e.poll();
  ASSERT_EQ(out.rows.size(), 3u);  // k = 3 waits: its half may still be on the way
  e.controller_status(0, {controller(4), controller(5)}, true);
  e.poll();
  ASSERT_EQ(out.rows.size(), 6u);
  EXPECT_FALSE(out.rows[3].has_controller);
  EXPECT_EQ(out.rows[3].row.q_ref, 3.0);    // controller(2) held
  EXPECT_EQ(out.rows[3].row.current, 4.0);
  EXPECT_EQ(out.rows[4].row.q_ref, 5.0);
  // timing: the held row has no controller compute time
  const json sum = e.summary();
  EXPECT_EQ(sum["timing"]["controller_compute_us"]["count"], 5);
  EXPECT_EQ(sum["timing"]["command_latency_us"]["count"], 6);
  EXPECT_DOUBLE_EQ(sum["timing"]["command_latency_us"]["max"].get<double>(), 6.0);
}

TEST(MonitorEngine, DuplicatesAndResentBatchesAreWrittenOnce) {
  const Scenario s = scenario();
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  e.telemetry(0, plants(0, 10), true);
  e.controller_status(0, controllers(0, 10), true);
  e.telemetry(0, plants(5, 15), true);  // 5..9 again (a resend, or a late joiner's history)
  e.controller_status(0, controllers(5, 15), true);
  e.poll();
  e.telemetry(0, plants(0, 15), true);  // all of it again, after the rows left
  e.poll();
  ASSERT_EQ(out.rows.size(), 15u);
  for (std::size_t i = 0; i < out.rows.size(); ++i) EXPECT_EQ(out.rows[i].row.k, static_cast<std::int64_t>(i));
  EXPECT_EQ(e.join().plant_duplicates(), 5 + 15);
  EXPECT_EQ(e.join().controller_duplicates(), 5);
}

TEST(MonitorEngine, AGapIsDeclaredAfterPatienceAndNamedInMissing) {
  const Scenario s = scenario(0.01, 10);  // 100 samples, patience 4 batches = 40 samples
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  e.controller_status(0, controllers(0, 100), true);
  e.telemetry(0, plants(0, 20), true);
  e.telemetry(0, plants(30, 69), true);  // 39 samples after the gap: not yet
  e.poll();
  EXPECT_EQ(out.rows.size(), 20u);
  e.telemetry(0, {plant(69)}, true);  // the 40th
  e.poll();
  ASSERT_EQ(out.rows.size(), 60u);
  EXPECT_EQ(out.rows[20].row.k, 30);
  ASSERT_EQ(e.join().gaps().size(), 1u);
  EXPECT_EQ(e.join().gaps()[0], std::make_pair(std::int64_t{20}, std::int64_t{29}));
  e.telemetry(0, plants(20, 30), true);  // too late now
  e.telemetry(0, plants(70, 100), true);
  e.event(end_event("plant", {{"samples", 100}, {"telemetry_published", 100}}), "plant");
  e.event(end_event("controller", {{"steps", 100}}), "controller");
  e.poll();
  EXPECT_TRUE(e.done());
  const json j = e.summary();
  EXPECT_FALSE(j["complete"].get<bool>());
  ASSERT_EQ(j["missing"].size(), 1u);
  EXPECT_EQ(j["missing"][0], "trajectory: 10 of 100 samples (k 20-29)");
  EXPECT_EQ(j["samples"], 90);
}

TEST(MonitorEngine, ForeignAndInvalidSamplesAreCountedNeverJoined) {
  const Scenario s = scenario();
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  auto forged = plants(0, 10);
  for (auto& p : forged) p.plant.q = 99.0;
  e.telemetry(0, forged, false);                   // not the session's plant
  e.controller_status(0, controllers(0, 10), false);
  e.telemetry(3, plants(0, 10), true);             // wrong axis
  e.telemetry(0, {plant(-1), plant(1000), plant(1LL << 40)}, true);  // beyond the horizon
  EXPECT_FALSE(e.event(end_event("plant", {{"samples", 1}}), "controller"));  // the controller speaking for the plant
  EXPECT_FALSE(e.event(end_event("plant", {{"samples", 1}}), ""));            // a stranger
  EXPECT_FALSE(e.event(end_event("launcher", {{"samples", 1}}), "plant"));
  e.poll(true);
  EXPECT_TRUE(out.rows.empty());
  EXPECT_TRUE(out.events.empty());
  EXPECT_FALSE(e.plant_ended());
  EXPECT_EQ(e.foreign(), 5);
  EXPECT_EQ(e.rejected("axis"), 1);
  EXPECT_EQ(e.rejected("horizon"), 3);
  // the genuine samples still join
  e.telemetry(0, plants(0, 10), true);
  e.controller_status(0, controllers(0, 10), true);
  e.poll();
  ASSERT_EQ(out.rows.size(), 10u);
  EXPECT_EQ(out.rows[9].row.q, 0.001 * 9.0);
}

TEST(MonitorEngine, EventsAreDedupedAndTheCompleteRecordSaysSo) {
  const Scenario s = scenario();
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  const EventRecord trip{40, 123, "plant", "watchdog_trip", "{\"missing_samples\":20}"};
  EXPECT_TRUE(e.event(trip, "plant"));
  EXPECT_FALSE(e.event(trip, "plant"));  // the transient-local history again
  EXPECT_TRUE(e.event({500, 9, "launcher", "fault_done", "{\"action\":\"kill\"}"}, "launcher"));
  e.telemetry(0, plants(0, 1000), true);
  e.controller_status(0, controllers(0, 1000), true);
  e.event(end_event("plant", {{"samples", 1000}, {"telemetry_published", 1000}}), "plant");
  e.event(end_event("controller", {{"steps", 1000}}), "controller");
  e.poll();
  EXPECT_TRUE(e.done());
  ASSERT_EQ(out.events.size(), 4u);
  EXPECT_EQ(out.events[0]["detail"]["missing_samples"], 20);
  const json j = e.summary();
  EXPECT_TRUE(j["complete"].get<bool>()) << j["missing"].dump();
  EXPECT_EQ(j["samples"], 1000);
  EXPECT_EQ(j["timing"]["watchdog_trips"], 1);
  EXPECT_EQ(j["timing"]["deadline_misses"], 10);  // k % 100 == 7
  EXPECT_EQ(j["record"]["events_duplicate"], 1);
  // rms_error from the rows: e = q_ref − q = 1 + k − 0.001 k
  double sq = 0.0;
  for (int k = 0; k < 1000; ++k) sq += std::pow(1.0 + k - 0.001 * k, 2);
  EXPECT_NEAR(j["rms_error"].get<double>(), std::sqrt(sq / 1000.0), 1e-9);
  EXPECT_DOUBLE_EQ(j["timing"]["command_latency_us"]["p50"].get<double>(), 5.0);
}

TEST(MonitorEngine, AControllerThatNeverReturnsDoesNotHoldRowsForever) {
  Scenario s = scenario(1.0, 100);  // 10000 samples; wait bound 1 s = 10000 samples
  s.duration = 2.0;                 // 20000
  Rows out;
  MonitorEngine e(s, "1", "d", out);
  e.controller_status(0, controllers(0, 100), true);
  e.telemetry(0, plants(0, 10101), true);  // the controller died after k = 99
  e.poll();
  // rows 100… wait for a controller half; beyond 10000 waiting the oldest leave with held values
  EXPECT_EQ(out.rows.size(), 101u);
  EXPECT_EQ(out.rows.back().row.q_ref, 100.0);  // controller(99) held
  e.poll(true);
  EXPECT_EQ(out.rows.size(), 10101u);
}

TEST(RunRecord, AResumedRecordEqualsAnUnbrokenOneByteForByte) {
  const Scenario s = scenario();  // 1000 samples, batches of 10
  // Plant and controller records of k in [from, to), ten at a time, each batch polled and flushed.
  const auto feed = [](MonitorEngine& e, RunRecord& rec, std::int64_t from, std::int64_t to) {
    for (std::int64_t k = from; k < to; k += 10) {
      e.telemetry(0, plants(k, k + 10), true);
      e.controller_status(0, controllers(k, k + 10), true);
      e.poll();
      rec.flush();
    }
  };
  test::TempDir whole, broken;
  const json plant_end{{"samples", 1000}, {"telemetry_published", 1000}};
  {
    RunRecord rec(whole.str(), 17);
    rec.create();
    MonitorEngine e(s, "1", "d", rec);
    feed(e, rec, 0, 1000);
    e.event(end_event("plant", plant_end), "plant");
    e.poll(true);
    rec.flush();
  }
  {  // the first monitor: killed after row 449 with half a row written
    RunRecord rec(broken.str(), 17);
    rec.create();
    MonitorEngine e(s, "1", "d", rec);
    feed(e, rec, 0, 450);
  }
  {
    std::ofstream torn(broken.str() + "/trajectory.csv", std::ios::app);
    torn << "450,0.045000000000000005,451,0.4";  // the kill hit mid-write
  }
  std::int64_t resumed_after = 0;
  {  // the restarted monitor: the writers' history from k = 300 on, then the rest
    RunRecord rec(broken.str(), 17);
    const auto r = rec.resume();
    EXPECT_EQ(r.torn_lines, 1);
    ASSERT_EQ(r.rows.size(), 450u);
    EXPECT_EQ(r.timing.size(), 450u);
    MonitorEngine e(s, "1", "d", rec);
    e.restore(r.rows, r.timing, r.events);
    resumed_after = static_cast<std::int64_t>(r.rows.size());
    feed(e, rec, 300, 1000);
    e.event(end_event("plant", plant_end), "plant");
    e.poll(true);
    rec.flush();
    EXPECT_EQ(e.join().plant_duplicates(), 150);
    const json j = e.summary();
    EXPECT_EQ(j["samples"], 1000);
    EXPECT_EQ(j["timing"]["deadline_misses"], 10);  // re-fed from timing.csv
    EXPECT_EQ(j["timing"]["command_latency_us"]["count"], 1000);
    EXPECT_EQ(j["record"]["resumed_after_rows"], 450);
  }
  EXPECT_EQ(resumed_after, 450);
  EXPECT_EQ(test::read_text(whole.str() + "/trajectory.csv"), test::read_text(broken.str() + "/trajectory.csv"));
  EXPECT_EQ(test::read_text(whole.str() + "/timing.csv"), test::read_text(broken.str() + "/timing.csv"));
  EXPECT_EQ(read_trajectory_csv(broken.str() + "/trajectory.csv").size(), 1000u);
  EXPECT_EQ(test::read_text(whole.str() + "/events.jsonl"), test::read_text(broken.str() + "/events.jsonl"));
}

TEST(RunRecord, TimingLongerThanTheTrajectoryIsCutBackToTheSameK) {
  const Scenario s = scenario();
  test::TempDir d;
  {
    RunRecord rec(d.str(), 17);
    rec.create();
    MonitorEngine e(s, "1", "d", rec);
    e.telemetry(0, plants(0, 20), true);
    e.controller_status(0, controllers(0, 20), true);
    e.poll();
    rec.flush();
  }
  {  // a kill between the timing write and the trajectory write: 5 timing rows more
    std::ofstream t(d.str() + "/timing.csv", std::ios::app);
    for (int k = 20; k < 25; ++k) t << k << ",0.002,1.000,0.000,0.000,2.000,0,0,0,1\n";
  }
  RunRecord rec(d.str(), 17);
  const auto r = rec.resume();
  EXPECT_EQ(r.rows.size(), 20u);
  EXPECT_EQ(r.timing.size(), 20u);
  EXPECT_EQ(r.timing.back().k, 19);
  const std::string timing = test::read_text(d.str() + "/timing.csv");
  EXPECT_EQ(std::count(timing.begin(), timing.end(), '\n'), 21);
}

TEST(RunRecord, AResumeOfManyRowsRestoresTheStateOfTheMonitorThatWroteThem) {
  const std::int64_t n = 100000;
  const Scenario s = scenario(10.0, 100);  // 1e5 samples
  test::TempDir d;
  const std::string traj = d.str() + "/trajectory.csv";
  json before;
  TrajectoryRow last;
  {
    RunRecord rec(d.str(), 17);
    rec.create();
    MonitorEngine e(s, "1", "d", rec);
    for (std::int64_t k = 0; k < n; k += 100) {
      e.telemetry(0, plants(k, k + 100), true);
      if (k % 1000 != 500) e.controller_status(0, controllers(k, k + 100), true);  // some rows hold
      e.poll();
      rec.flush();
    }
    e.event(EventRecord{5, 9, "plant", "watchdog_trip", "{}"}, "plant");
    e.poll(true);
    rec.flush();
    before = e.summary();
    last = e.last_row();
  }
  const auto size = std::filesystem::file_size(traj);
  std::ofstream(traj, std::ios::app) << "100000,10.000000000000002,1.0,0.";  // a torn last line
  RunRecord rec(d.str(), 17);
  const auto r = rec.resume();
  EXPECT_EQ(r.torn_lines, 1);
  EXPECT_EQ(std::filesystem::file_size(traj), size);  // the torn line is cut
  ASSERT_EQ(r.rows.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(r.timing.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(r.events.size(), 1u);
  MonitorEngine e(s, "1", "d", rec);
  e.restore(r.rows, r.timing, r.events);
  json after = e.summary();
  // what only the first monitor saw: the controller's samples and that it did not resume
  for (json* j : {&before, &after}) {
    j->at("timing").erase("controller_samples_received");
    j->erase("record");
  }
  EXPECT_EQ(before, after) << before.dump(1) << "\n" << after.dump(1);
  EXPECT_GT(after["timing"]["command_latency_us"]["count"], 65536);  // past the exact buffer
  EXPECT_EQ(after["timing"]["deadline_misses"], 1000);
  EXPECT_EQ(after["timing"]["watchdog_trips"], 1);
  EXPECT_EQ(e.rows_written(), n);
  EXPECT_EQ(e.last_row().k, n - 1);
  EXPECT_EQ(e.last_row().current, last.current);
  EXPECT_EQ(e.last_row().q_meas, last.q_meas);
  EXPECT_EQ(e.join().next_k(), n);
}

TEST(RunRecord, ResumeMemoryDoesNotGrowWithTheRecord) {
#ifdef DOBLAB_ASAN
  GTEST_SKIP() << "under ASan the resident set holds its quarantine and shadow memory, not the program's";
#endif
  const std::int64_t n = 300000;
  test::TempDir d;
  {  // the files of a 3e5-row run, written a thousand rows at a time
    std::ofstream traj(d.str() + "/trajectory.csv"), timing(d.str() + "/timing.csv");
    traj << trajectory_csv_header() << "\n";
    timing << RunRecord::timing_header() << "\n";
    std::string t, m;
    for (std::int64_t k = 0; k < n; ++k) {
      JoinedSample j;
      const double x = static_cast<double>(k) / 3.0;  // 17 significant digits in every column
      j.row = TrajectoryRow{k, 1e-4 * static_cast<double>(k), x, x / 7, x / 11, x / 13, x / 17, x / 19, x / 23,
                            x / 29, x / 31, x / 37};
      j.command_latency_ns = 1000 * (k % 10 + 1);
      j.has_controller = true;
      append_trajectory_line(t, j.row, 17);
      RunRecord::append_timing_line(m, j);
      if (k % 1000 == 999) {
        traj << t;
        timing << m;
        t.clear();
        m.clear();
      }
    }
  }
  const auto bytes = std::filesystem::file_size(d.str() + "/trajectory.csv");
  ASSERT_GT(bytes, 50'000'000u);
  if (!test::reset_peak_memory()) GTEST_SKIP() << "no /proc/self/clear_refs";
  const long base = test::peak_memory_kib();
  const Scenario s = scenario(30.0, 100);
  RunRecord rec(d.str(), 17);
  MonitorEngine e(s, "1", "d", rec);
  {
    const auto r = rec.resume();
    e.restore(r.rows, r.timing, r.events);
  }
  const long peak = test::peak_memory_kib();
  EXPECT_EQ(e.rows_written(), n);
  EXPECT_EQ(e.last_row().k, n - 1);
  // Reading the files whole cost their size and more (≈ 100 MB here); line by line it is the
  // read buffers and the percentiles' bounded buffers (4 × 64 Ki doubles = 2 MB).
  EXPECT_LT(peak - base, 8 * 1024) << "peak RSS +" << peak - base << " KiB resuming " << bytes << " bytes";
  std::printf("resume of %lld rows (%llu B trajectory.csv): peak RSS +%ld KiB\n", static_cast<long long>(n),
              static_cast<unsigned long long>(bytes), peak - base);
}

TEST(RunRecord, AForeignFileIsNotResumed) {
  test::TempDir d;
  std::ofstream(d.str() + "/trajectory.csv") << "a,b,c\n1,2,3\n";
  RunRecord rec(d.str(), 17);
  try {
    rec.resume();
    FAIL() << "resumed a file that is not ours";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.csv: not a record of this doblab (header 'a,b,c'"),
              std::string::npos)
        << e.what();
  }
}

TEST(RecordHistory, DepthCoversTheLongestMonitorDowntimePlusTwoSeconds) {
  Scenario s;  // T_s = 1e-4, batches of 100
  s.duration = 2.0;
  EXPECT_EQ(longest_monitor_downtime(s), 0);
  EXPECT_EQ(record_history_depth(s), 200 + 16);  // ⌈2 s / (1e-4·100)⌉ + 16
  Fault crash, restart, crash2;
  crash.kind = FaultKind::monitor_crash;
  crash.k_from = crash.k_to = 3000;
  restart.kind = FaultKind::monitor_restart;
  restart.k_from = restart.k_to = 8000;
  crash2.kind = FaultKind::monitor_crash;  // a crash nobody returns from: no history for it
  crash2.k_from = crash2.k_to = 12000;
  s.faults.faults = {crash, restart, crash2};
  EXPECT_EQ(longest_monitor_downtime(s), 5000);
  EXPECT_EQ(record_history_depth(s), 50 + 216);
  s.sample_time = 1e-3;  // 1 kHz: the margin shrinks, the downtime counts as written
  s.network.telemetry_batch = 10;
  EXPECT_EQ(record_history_depth(s), 500 + 200 + 16);
  s.faults.faults[1].k_from = s.faults.faults[1].k_to = 3000 + 100'000'000;
  EXPECT_EQ(record_history_depth(s), kMaxRecordHistory);
}

// A full disk while the monitor writes: the write fails with the path and errno text, and every
// record file still ends at a whole line (never a row cut mid-way under its final name).
TEST(RunRecord, AFullDiskLeavesOnlyWholeLines) {
  test::TempDir dir;
  if (::mount("tmpfs", dir.str().c_str(), "tmpfs", 0, "size=64k") != 0) GTEST_SKIP() << "mounting a tmpfs is not permitted here";
  const Scenario s = scenario();
  std::string error;
  {
    RunRecord rec(dir.str(), 17);
    rec.create();
    MonitorEngine e(s, "1", "d", rec);
    try {
      for (std::int64_t k = 0; k < 1000; k += 10) {
        e.telemetry(0, plants(k, k + 10), true);
        e.controller_status(0, controllers(k, k + 10), true);
        e.poll();
        rec.flush();
      }
    } catch (const OutputError& x) {
      error = x.what();
    }
  }
  EXPECT_NE(error.find("write failed: No space left on device"), std::string::npos) << error;
  for (const char* f : {"/trajectory.csv", "/timing.csv"}) {
    const std::string text = test::read_text(dir.str() + f);
    ASSERT_FALSE(text.empty()) << f;
    EXPECT_EQ(text.back(), '\n') << f << " ends mid-line";
  }
  const auto rows = read_trajectory_csv(dir.str() + "/trajectory.csv");  // parses: whole rows only
  EXPECT_GT(rows.size(), 0u);
  EXPECT_LT(rows.size(), 1000u);
  ::umount2(dir.str().c_str(), MNT_DETACH);
}
