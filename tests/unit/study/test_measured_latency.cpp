// analysis/measured_latency.hpp and `doblab analyze --latency-from RUN_DIR`: the latency of a
// realtime record (timing.csv), of a simulate/lockstep record (its seeded link model), and a
// recorded run with a known fractional delay predicted exactly.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/analysis/analyzer.hpp"
#include "core/study/measured_latency.hpp"
#include "tests/unit/test_memory.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::test;
using nlohmann::json;

namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

json analyze_json(const std::string& args) {
  const auto r = run_command(doblab_bin() + " analyze " + args + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return json::parse(r.output.substr(r.output.find('{')), nullptr, false);
}

double max_pole_distance(const json& a, const json& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, std::hypot(a[i][0].get<double>() - b[i][0].get<double>(),
                                       a[i][1].get<double>() - b[i][1].get<double>()));
  }
  return worst;
}

}  // namespace

TEST(MeasuredLatency, RealtimeRecordTakesTimingCsvLatencyInSamplesWithoutTheMissingRows) {
  TempDir d;
  write(d.str() + "/summary.json", R"({"command": "run", "mode": "realtime", "samples": 5, "scenario": {"sample_time": 1e-3}})");
  write(d.str() + "/timing.csv",
        "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,watchdog,late,"
        "controller_sample\n"
        "0,0,200.000,0,0,0,0,0,0,1\n1,0.001,300.000,0,0,0,0,0,0,1\n2,0.002,-0.001,0,0,0,1,0,0,1\n"
        "3,0.003,400.000,0,0,0,0,0,0,1\n4,0.004,1500.000,0,0,0,0,0,0,1\n");
  const auto m = analysis::measured_latency(d.str());
  EXPECT_EQ(m.mode, "realtime");
  EXPECT_EQ(m.count, 4);
  EXPECT_NEAR(m.mean, (0.2 + 0.3 + 0.4 + 1.5) / 4.0, 1e-12);
  EXPECT_NEAR(m.min, 0.2, 1e-12);
  EXPECT_NEAR(m.max, 1.5, 1e-12);
  EXPECT_NEAR(m.p50, 0.3, 1e-12);  // nearest rank
  EXPECT_NEAR(m.mean_us(), 600.0, 1e-9);
  // The prediction uses the mean (0.6 samples) and reports the p99 (1.5) verdict too; the
  // config has the run's T_s (1 ms), a config at 0.1 ms would see 10× the samples.
  const Scenario s = paper_scenario("fig5.yaml");
  EXPECT_NEAR(analysis::latency_prediction_json(m, paper_scenario("fig5.yaml", {"sample_time=1e-4"}))["loop_delay_samples"].get<double>(),
              6.0, 1e-9);
  const json j = analysis::latency_prediction_json(m, s);
  EXPECT_NEAR(j["loop_delay_samples"].get<double>(), 0.6, 1e-12);
  EXPECT_NEAR(j["p99_prediction"]["loop_delay_samples"].get<double>(), 1.5, 1e-12);
  const auto at = [&](double delay) {
    return analysis::analyze_outer(analysis::LoopParams::from(analysis::with_loop_delay(s, delay))).max_pole_modulus;
  };
  EXPECT_EQ(j["prediction"]["max_pole_modulus"].get<double>(), at(0.6));
  EXPECT_EQ(j["p99_prediction"]["max_pole_modulus"].get<double>(), at(1.5));
  EXPECT_NE(at(0.6), at(1.5));
}

TEST(MeasuredLatency, BadRecordsAreNamed) {
  TempDir d;
  EXPECT_THROW(analysis::measured_latency(d.str() + "/nope"), std::invalid_argument);
  try {
    analysis::measured_latency(d.str());
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json: file not found"), std::string::npos) << e.what();
  }
  write(d.str() + "/summary.json", R"({"command": "run", "mode": "realtime", "scenario": {"sample_time": 1e-4}})");
  write(d.str() + "/timing.csv", "k,t,command_latency_us,x\n0,0,abc,1\n");
  try {
    analysis::measured_latency(d.str());
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("timing.csv:2"), std::string::npos) << e.what();
  }
  const auto r = run_command(doblab_bin() + " analyze " + paper("fig5.yaml") + " --latency-from " + d.str() + "/nope");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--latency-from: " + d.str() + "/nope: not a directory"), std::string::npos) << r.output;

  // A FIFO where a record file belongs is named, never opened (it would block for a writer).
  TempDir f;
  ASSERT_EQ(::mkfifo((f.str() + "/summary.json").c_str(), 0600), 0);
  const auto fifo = run_command("timeout 20 " + doblab_bin() + " analyze " + paper("fig5.yaml") + " --latency-from " + f.str());
  EXPECT_EQ(fifo.exit_code, 2) << fifo.output;
  EXPECT_NE(fifo.output.find(f.str() + "/summary.json: is a FIFO (named pipe)"), std::string::npos) << fifo.output;
  ::unlink((f.str() + "/summary.json").c_str());
  write(f.str() + "/summary.json", R"({"command": "run", "mode": "realtime", "scenario": {"sample_time": 1e-4}})");
  ASSERT_EQ(::mkfifo((f.str() + "/timing.csv").c_str(), 0600), 0);
  try {
    analysis::measured_latency(f.str());
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("timing.csv: is a FIFO"), std::string::npos) << e.what();
  }
}

TEST(MeasuredLatency, SimulateRecordWithAFractionalDelayIsPredictedExactly) {
  TempDir d;
  const std::string delays = " --set network.command_delay.fraction=0.37 --set network.state_delay.fraction=0.21";
  const auto sim = run_command(doblab_bin() + " simulate " + paper("fig5.yaml") + delays + " --out " + d.str());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const json with_delay = analyze_json(paper("fig5.yaml") + delays);
  const json from_run = analyze_json(paper("fig5.yaml") + " --latency-from " + d.str());
  EXPECT_LT(max_pole_distance(with_delay["outer"]["poles"], from_run["outer"]["poles"]), 1e-12);
  EXPECT_NEAR(from_run["latency_from"]["loop_delay_samples"].get<double>(), 0.58, 1e-12);
  EXPECT_EQ(from_run["latency_from"]["samples_with_latency"], 1000);
  EXPECT_NEAR(from_run["outer"]["max_pole_modulus"].get<double>(), with_delay["outer"]["max_pole_modulus"].get<double>(), 1e-12);
  // and not the config's own (zero) delay: the poles move
  const json none = analyze_json(paper("fig5.yaml"));
  EXPECT_GT(from_run["outer"]["S_peak"].get<double>() - none["outer"]["S_peak"].get<double>(), 1.0);  // 3.08 vs 1.31
}

TEST(MeasuredLatency, JitteredSimulateRecordEntersWithItsSampleMean) {
  TempDir d;
  const auto sim = run_command(doblab_bin() + " simulate " + paper("fig5.yaml") +
                               " --set 'network.command_delay.jitter={distribution: uniform, scale: 0.8}'"
                               " --set network.loss.command=0.1 --set duration=5 --out " + d.str());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const auto m = analysis::measured_latency(d.str());
  EXPECT_EQ(m.mode, "lockstep");
  EXPECT_NEAR(static_cast<double>(m.count), 4500.0, 100.0);  // 10 % of the 5000 commands lost
  EXPECT_NEAR(m.mean, 0.4, 0.02);                               // U[0, 0.8)
  EXPECT_NEAR(m.p99, 0.792, 0.01);
  EXPECT_GE(m.min, 0.0);
  EXPECT_LT(m.max, 0.8);
}

// A realtime record is read a line at a time into streaming percentiles: 2 million rows (a
// 16 MB vector before) leave the peak memory where it was, and the figures stay right (within
// the histogram's 2^-11 for the percentiles beyond 65 536 values; the mean exact).
TEST(MeasuredLatency, ALongRealtimeRecordIsReadInBoundedMemory) {
  TempDir d;
  write(d.str() + "/summary.json", R"({"command": "run", "mode": "realtime", "scenario": {"sample_time": 1e-3}})");
  {
    std::ofstream out(d.str() + "/timing.csv");
    out << "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,watchdog,"
           "late,controller_sample\n";
    for (int k = 0; k < 2'000'000; ++k) out << k << ",0," << (k % 2 ? 300 : 100) << ",0,0,1,0,0,0,1\n";
  }
#if !DOBLAB_ASAN
  ASSERT_TRUE(reset_peak_memory());
  const long before = peak_memory_kib();
#endif
  const analysis::MeasuredLatency m = analysis::measured_latency(d.str());
#if !DOBLAB_ASAN
  std::printf("latency of 2e6 rows: peak RSS +%ld KiB\n", peak_memory_kib() - before);
  EXPECT_LT(peak_memory_kib() - before, 4096);
#endif
  EXPECT_EQ(m.count, 2'000'000);
  EXPECT_NEAR(m.mean, 0.2, 1e-12);  // (0.1 + 0.3)/2 samples of 1 ms
  EXPECT_NEAR(m.p90, 0.3, 0.3 * 0x1.0p-11);
  EXPECT_NE(m.source.find("percentiles from a histogram, within 0.05 %"), std::string::npos) << m.source;
  EXPECT_NEAR(m.min, 0.1, 1e-15);
  EXPECT_NEAR(m.max, 0.3, 1e-15);
}
