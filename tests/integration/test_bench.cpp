// Smoke test of `doblab bench`: a tiny run (--tiny: one repetition, a few hundred
// samples per figure) that checks the JSON schema and that nothing is left behind. No timing
// assertions: the figures of a tiny run on a CI machine mean nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/unit/test_support.hpp"

using namespace doblab::test;
using nlohmann::json;

namespace {

void expect_positive(const json& j, const std::string& ptr) {
  const json::json_pointer p(ptr);
  ASSERT_TRUE(j.contains(p)) << ptr;
  ASSERT_TRUE(j.at(p).is_number()) << ptr << " = " << j.at(p).dump();
  EXPECT_GT(j.at(p).get<double>(), 0.0) << ptr;
}

void expect_non_negative(const json& j, const std::string& ptr) {
  const json::json_pointer p(ptr);
  ASSERT_TRUE(j.contains(p)) << ptr;
  ASSERT_TRUE(j.at(p).is_number()) << ptr << " = " << j.at(p).dump();
  EXPECT_GE(j.at(p).get<double>(), 0.0) << ptr;
}

// Percentile objects: every key present; a number (>= 0) or null when no sample qualified.
void expect_percentiles(const json& j, const std::string& ptr) {
  const json::json_pointer p(ptr);
  ASSERT_TRUE(j.contains(p)) << ptr;
  for (const char* k : {"p50", "p90", "p99", "p99_9", "max"}) {
    ASSERT_TRUE(j.at(p).contains(k)) << ptr << "/" << k;
    const json& v = j.at(p)[k];
    EXPECT_TRUE(v.is_null() || (v.is_number() && v.get<double>() >= 0.0)) << ptr << "/" << k << " = " << v.dump();
  }
}

}  // namespace

TEST(Bench, TinyRunWritesTheSchema) {
  TempDir dir;
  const std::string out = dir.str() + "/bench.json";
  const auto r = run_command("timeout -k 10 150 " + doblab_bin() + " bench --tiny --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("| figure | doblab | bare Fast DDS baseline | ratio |"), std::string::npos) << r.output;
  const json j = json::parse(read_text(out));
  EXPECT_EQ(j["schema"], "doblab-bench/1");
  EXPECT_TRUE(j["errors"].empty()) << j["errors"].dump();
  EXPECT_GE(j["repetitions"].get<int>(), 1);

  ASSERT_TRUE(j["machine"]["cpu_model"].is_string());
  expect_positive(j, "/machine/cores");
  ASSERT_TRUE(j["machine"]["kernel"].is_string());

  for (const char* qos : {"reliable", "best_effort"}) {
    const std::string b = std::string("/baseline/lockstep/") + qos;
    expect_positive(j, b + "/exchanges_per_second");
    expect_percentiles(j, b + "/rtt_us");
    expect_positive(j, b + "/rtt_us/p50");
  }
  for (const char* run : {"no_monitor", "monitor", "no_monitor_reliable_qos", "monitor_dashboard_client", "monitor_foxglove_client"}) {
    expect_positive(j, std::string("/lockstep/") + run + "/steps_per_second");
  }
  // The Foxglove client subscribed to every channel and got every sample on plant and controller.
  const json& fox = j["lockstep"]["monitor_foxglove_client"]["repetitions"][0];
  EXPECT_TRUE(fox["beside"].value("connected", false)) << fox.dump();
  EXPECT_GE(fox["beside"].value("messages", 0), 2 * fox.value("samples", 1)) << fox.dump();
  EXPECT_TRUE(j["ratios"]["foxglove_cost"].is_number()) << j["ratios"].dump();
  // The security case (docs/security.md): secure lockstep run and secure bare ping-pong.
  expect_positive(j, "/security/lockstep/steps_per_second");
  expect_positive(j, "/security/baseline/exchanges_per_second");
  expect_positive(j, "/ratios/secure_lockstep_vs_secure_pingpong");
  expect_positive(j, "/ratios/secure_lockstep_vs_lockstep");
  // Sessions cost: the same ping-pong bare and with the session machinery, lockstep and periodic.
  expect_positive(j, "/sessions/lockstep_bare/exchanges_per_second");
  expect_positive(j, "/sessions/lockstep_sessions/exchanges_per_second");
  EXPECT_TRUE(j["ratios"]["sessions_cost"].is_number()) << j["ratios"].dump();
  expect_non_negative(j, "/sessions/periodic_bare/overrun_pct");
  expect_non_negative(j, "/sessions/periodic_sessions/overrun_pct");
  EXPECT_EQ(j["sessions"]["periodic_rate_hz"], 10000);
  // The session ping-pong really ran with sessions and trusted its peer (no foreign replies).
  const json& sr = j["sessions"]["lockstep_sessions"]["repetitions"][0];
  EXPECT_TRUE(sr.value("session", false)) << sr.dump();
  EXPECT_EQ(sr.value("foreign", -1), 0) << sr.dump();
  EXPECT_FALSE(j["sessions"]["lockstep_bare"]["repetitions"][0].value("session", true));

  ASSERT_TRUE(j["realtime"].is_array());
  ASSERT_EQ(j["realtime"].size(), 4u);
  const int rates[] = {1000, 2000, 5000, 10000};
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string p = "/realtime/" + std::to_string(i);
    EXPECT_EQ(j["realtime"][i]["rate_hz"], rates[i]);
    expect_percentiles(j, p + "/doblab/latency_us");
    expect_non_negative(j, p + "/doblab/deadline_miss_pct");
    expect_positive(j, p + "/doblab/samples_total");
    expect_percentiles(j, p + "/doblab/wake_latency_us");
    expect_non_negative(j, p + "/doblab/loop_involuntary_switches");  // the plant's loop thread's
    expect_non_negative(j, p + "/doblab/controller_loop_involuntary_switches");  // the controller's listener
    expect_percentiles(j, p + "/baseline/rtt_us");
    expect_non_negative(j, p + "/baseline/overrun_pct");
    expect_positive(j, p + "/baseline/periods_total");
    EXPECT_TRUE(j.at(json::json_pointer(p + "/ratios")).contains("p99"));
    EXPECT_TRUE(j.at(json::json_pointer(p + "/ratios")).contains("miss_vs_overrun"));
  }
  ASSERT_TRUE(j["realtime"][0]["repetitions"]["doblab"][0]["plant"].contains("scheduling"));
  ASSERT_TRUE(j["realtime"][0]["repetitions"]["baseline"][0].contains("scheduling"));

  expect_positive(j, "/simulate/with_friction/samples_per_second");
  expect_positive(j, "/simulate/without_friction/samples_per_second");
  expect_positive(j, "/analyze/in_process_ms");
  expect_positive(j, "/analyze/subprocess_ms");

  for (const char* k : {"lockstep_vs_reliable", "lockstep_vs_best_effort", "monitor_cost",
                        "realtime_1000hz_p99_vs_baseline", "realtime_10000hz_miss_vs_baseline_overrun"}) {
    EXPECT_TRUE(j["ratios"].contains(k)) << k;
  }
  expect_positive(j, "/ratios/lockstep_vs_reliable");
  ASSERT_TRUE(j["targets"].is_array());
  EXPECT_GE(j["targets"].size(), 6u);

  // Nothing left behind: no baseline or node process on the bench's domains, no temp directory.
  for (const char* which : {"doblab", "baseline"}) {
    const std::string d = std::to_string(j["domains"][which].get<int>());
    const auto left = run_command("pgrep -f -- '(network.domain=" + d + "|--domain " + d + ")( |$)'");
    EXPECT_NE(left.exit_code, 0) << "left running:\n" << left.output;
  }
  EXPECT_FALSE(std::filesystem::exists(j["temp_dir"].get<std::string>()));
}

// --only / --rates: just the selected groups run, and the table shows just their rows.
TEST(Bench, OnlySelectsGroups) {
  TempDir dir;
  const std::string out = dir.str() + "/bench.json";
  const auto r = run_command("timeout -k 10 120 " + doblab_bin() + " bench --tiny --only sessions --rates 2000 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json j = json::parse(read_text(out));
  EXPECT_EQ(j["groups"], json::array({"sessions"}));
  EXPECT_TRUE(j["realtime"].empty());
  EXPECT_TRUE(j["lockstep"]["no_monitor"]["repetitions"].empty());
  EXPECT_FALSE(j.contains("simulate"));
  expect_positive(j, "/sessions/lockstep_sessions/exchanges_per_second");
  EXPECT_EQ(j["sessions"]["periodic_rate_hz"], 2000);
  EXPECT_NE(r.output.find("| sessions and partitions cost"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("| lockstep rate with monitor"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Realtime detail"), std::string::npos) << r.output;
}

namespace {
const json* loop_row(const json& profile) {
  const json* found = nullptr;
  for (const auto& r : profile["threads"]) {
    if (r["loop"].get<bool>()) {
      EXPECT_EQ(found, nullptr) << "two loop threads: " << profile.dump();
      found = &r;
    }
  }
  return found;
}
}  // namespace

// --profile: each node's threads over its loop, in the JSON and the table. The loop thread is
// marked — the plant's own and the controller's state listener (a DDS receive thread, woken once
// per state: not the controller's main thread, which waits for the end) — and doblab's own
// threads carry their names.
TEST(Bench, ProfileSaysWhereTheThreadsSpentTheLoop) {
  TempDir dir;
  const std::string out = dir.str() + "/bench.json";
  const auto r = run_command("timeout -k 10 120 " + doblab_bin() + " bench --tiny --only realtime --rates 2000 --profile --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Where the threads spent the loop"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| plant | doblab-plant (loop) |"), std::string::npos) << r.output;
  const json j = json::parse(read_text(out));
  const json& rep = j["realtime"][0]["repetitions"]["doblab"].back();
  ASSERT_TRUE(rep.contains("profile")) << rep.dump();
  const double samples = rep["samples"].get<double>();
  ASSERT_GE(samples, 100);
  for (const char* node : {"plant", "controller", "monitor"}) ASSERT_TRUE(rep["profile"].contains(node)) << node;
  const json* plant = loop_row(rep["profile"]["plant"]);
  const json* controller = loop_row(rep["profile"]["controller"]);
  ASSERT_NE(plant, nullptr);
  ASSERT_NE(controller, nullptr);
  EXPECT_EQ((*plant)["name"], "doblab-plant");
  // One wake-up per sample at least (a sleep to each deadline; a listener call per state).
  EXPECT_GE((*plant)["voluntary"].get<double>(), 0.5 * samples);
  EXPECT_GE((*controller)["voluntary"].get<double>(), 0.5 * samples);
  bool record_thread = false;
  for (const auto& t : rep["profile"]["plant"]["threads"]) record_thread = record_thread || t["name"] == "doblab.record";
  EXPECT_TRUE(record_thread) << rep["profile"]["plant"].dump();
  EXPECT_FALSE(rep["plant"].contains("profile"));  // moved to the repetition's "profile"
}

TEST(Bench, BadOptionsExit2) {
  for (const char* args : {"--bogus", "--repetitions 2", "--repetitions x", "--out", "--config /nonexistent.yaml",
                           "--only", "--only bogus", "--only ,", "--rates 50", "--rates 1000.5", "--rates x"}) {
    const auto r = run_command(doblab_bin() + " bench " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("doblab bench"), std::string::npos) << r.output;
  }
}

TEST(Bench, PingpongBadOptionsExit2) {
  const std::string pp = std::string(DOBLAB_BIN_DIR) + "/doblab-pingpong";
  for (const char* args : {"", "--role ping", "--role pong --domain 300", "--role ping --domain 5 --qos fast"}) {
    const auto r = run_command(pp + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  }
}
