#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include <fstream>
#include <sstream>

#include "dashboard/replay.hpp"
#include "dashboard/run_reader.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
using namespace doblab::dashboard;

namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A run directory as `doblab run` writes it: k = 3 missing from the telemetry.
void make_run(const std::string& d) {
  write(d + "/trajectory.csv",
        "k,t,q_ref,q,qdot,current,tau_dis,tau_dis_hat,current_applied,qdd_des,q_meas,v_meas\n"
        "0,0,1,0,0,3.5,0,0.1,0,0,0,0\n"
        "1,0.001,1,0.25,1,2.5,0.01,0.2,3.5,0,0.25,1\n"
        "2,0.002,1,0.5,1,1.5,0.02,0.3,2.5,0,0.5,1\n"
        "4,0.004,1,0.75,1,0.5,0.04,0.5,1.5,0,0.75,1\n");
  write(d + "/timing.csv",
        "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,watchdog,late\n"
        "0,0,50.0,0,0,1,0,0,0\n"
        "1,0.001,70.0,0,0,1,1,0,0\n"
        "2,0.002,-0.001,0,0,1,1,1,1\n"
        "4,0.004,90.0,0,0,1,0,1,0\n");
  write(d + "/events.jsonl",
        "{\"k\":0,\"kind\":\"mode\",\"source\":\"plant\",\"detail\":{\"mode\":\"lockstep\"}}\n"
        "{\"k\":2,\"kind\":\"watchdog_trip\",\"source\":\"plant\",\"detail\":{\"missing_samples\":20}}\n");
  write(d + "/launcher.jsonl", "{\"kind\":\"fault_injected\",\"node\":\"controller\",\"signal\":\"SIGKILL\",\"t\":0.003}\n");
  write(d + "/summary.json",
        "{\"command\":\"run\",\"mode\":\"lockstep\",\"plant\":{\"rejected_by_reason\":{\"stale\":2}},"
        "\"scenario\":{\"name\":\"tiny\",\"mode\":\"lockstep\",\"sample_time\":0.001,\"inertia\":0.003,"
        "\"torque_constant\":0.25,\"nominal_inertia\":0.003,\"nominal_torque_constant\":0.25,\"dob_bandwidth\":100.0,"
        "\"dob_variant\":\"paper\",\"kp\":100.0,\"kd\":20.0,\"derivative_on\":\"error\",\"velocity_bandwidth\":null,"
        "\"velocity_filter\":\"digital\",\"state_delay_samples\":0.0,\"command_delay_samples\":0.0}}\n");
}

}  // namespace

TEST(DashboardRunReader, ReadsEveryFileOfARunDirectory) {
  test::TempDir d;
  make_run(d.str());
  const RunDirectory r = read_run_directory(d.str());
  ASSERT_EQ(r.points.size(), 4u);
  EXPECT_TRUE(r.has_timing);
  EXPECT_TRUE(r.has_controller);
  EXPECT_DOUBLE_EQ(r.sample_time, 0.001);
  EXPECT_EQ(r.points[3].k, 4);
  EXPECT_DOUBLE_EQ(r.points[3].q, 0.75);
  EXPECT_DOUBLE_EQ(r.points[1].current, 2.5);
  EXPECT_DOUBLE_EQ(r.points[1].current_applied, 3.5);
  EXPECT_DOUBLE_EQ(r.points[2].tau_hat, 0.3);
  EXPECT_DOUBLE_EQ(r.points[1].latency_us, 70.0);
  EXPECT_TRUE(std::isnan(r.points[2].latency_us));  // no command that sample
  EXPECT_EQ(r.points[0].misses, 0);
  EXPECT_EQ(r.points[2].misses, 2);                // cumulative
  EXPECT_EQ(r.points[2].late, 1);
  EXPECT_EQ(r.points[2].watchdog, 1);
  EXPECT_EQ(r.points[2].lost, 0);
  EXPECT_EQ(r.points[3].lost, 1);                  // k = 3 never arrived
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[1]["kind"], "watchdog_trip");
  EXPECT_DOUBLE_EQ(r.events[1]["t"].get<double>(), 0.002);
  EXPECT_EQ(r.events[2]["kind"], "fault_injected");  // launcher record at k = round(t/T_s)
  EXPECT_EQ(r.events[2]["k"], 3);
  EXPECT_EQ(r.events[2]["detail"]["node"], "controller");

  const LatencyStats s = latency_stats(r);
  EXPECT_EQ(s.count(), 3);
  EXPECT_DOUBLE_EQ(s.percentile(0.5), 70.0);
  EXPECT_DOUBLE_EQ(s.max(), 90.0);
}

TEST(DashboardRunReader, ReplayPayloadCarriesMetaPredictionAndCounters) {
  test::TempDir d;
  make_run(d.str());
  const auto j = replay_payload(read_run_directory(d.str()), 1000);
  EXPECT_EQ(j["meta"]["name"], "tiny");
  EXPECT_DOUBLE_EQ(j["meta"]["x"].get<double>(), 0.1);  // α·g·T_s = 1·100·0.001
  EXPECT_EQ(j["series"]["k"].size(), 4u);
  EXPECT_EQ(j["events"].size(), 3u);
  EXPECT_EQ(j["stats"]["counters"]["plant"]["rejected_by_reason"]["stale"], 2);
  EXPECT_EQ(j["stats"]["deadline_misses"], 2);
  ASSERT_TRUE(j["prediction"].contains("max_pole_modulus")) << j["prediction"].dump();
  EXPECT_FALSE(j["prediction"].contains("response"));  // no scenario.resolved.yaml: no reference known
}

TEST(DashboardRunReader, ScenarioThatDoesNotLoadIsReportedNotFatalRunJsonGivesTheRunId) {
  test::TempDir d;
  make_run(d.str());
  write(d.str() + "/scenario.resolved.yaml", "name: tiny\nbogus_key: 1\n");
  write(d.str() + "/run.json", "{\"run_id\":\"00c0ffee00000001\",\"version\":\"0.1.0-test\"}\n");
  const RunDirectory r = read_run_directory(d.str());
  EXPECT_FALSE(r.scenario);
  EXPECT_NE(r.scenario_error.find("scenario.resolved.yaml:1:"), std::string::npos) << r.scenario_error;
  EXPECT_EQ(r.points.size(), 4u);
  const auto j = replay_payload(r, 100);
  EXPECT_EQ(j["meta"]["run_id"], "00c0ffee00000001");
  EXPECT_EQ(j["meta"]["version"], "0.1.0-test");
  EXPECT_NE(j["prediction"]["response_note"].get<std::string>().find("did not load"), std::string::npos);
  EXPECT_TRUE(j["prediction"].contains("max_pole_modulus"));  // still from summary.json
}

TEST(DashboardRunReader, MalformedFilesNameFileAndLine) {
  test::TempDir d;
  make_run(d.str());
  write(d.str() + "/timing.csv", "k,command_latency_us\n0,12\n1,abc\n");
  try {
    read_run_directory(d.str());
    FAIL() << "expected RunDirError";
  } catch (const RunDirError& e) {
    EXPECT_NE(std::string(e.what()).find("timing.csv:3: column 'command_latency_us': expected a number, got 'abc'"),
              std::string::npos)
        << e.what();
  }
  write(d.str() + "/timing.csv", "k\n0\n");
  write(d.str() + "/events.jsonl", "{\"k\":0}\nnot json\n");
  EXPECT_THROW(
      {
        try {
          read_run_directory(d.str());
        } catch (const RunDirError& e) {
          EXPECT_NE(std::string(e.what()).find("events.jsonl:2: not a JSON object"), std::string::npos) << e.what();
          throw;
        }
      },
      RunDirError);
  write(d.str() + "/trajectory.csv", "k,t\n0,0\n");
  EXPECT_THROW(read_run_directory(d.str()), RunDirError);  // no q column
  EXPECT_THROW(read_run_directory(d.str() + "/nope"), RunDirError);
}

TEST(DashboardRunReader, AFifoInTheRunDirectoryIsNamedNotOpened) {
  for (const char* name : {"summary.json", "run.json", "events.jsonl", "timing.csv"}) {
    test::TempDir d;
    make_run(d.str());
    std::filesystem::remove(d.path / name);
    ASSERT_EQ(::mkfifo((d.path / name).c_str(), 0600), 0) << name;
    try {
      read_run_directory(d.str());  // would block for a writer if it opened the FIFO
      ADD_FAILURE() << name << ": expected RunDirError";
    } catch (const RunDirError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(name) + ": is a FIFO (named pipe)"), std::string::npos) << e.what();
    }
  }
}


// A run of several axes is read one joint at a time (docs/design.md §12): without --axis it is
// refused naming the choice; with it, that joint's rows, its summary entry and its decoupled
// loop (J_m = M_ii at the initial configuration) for the prediction.
TEST(RunReader, ARunOfSeveralAxesIsReadOneJointAtATime) {
  test::TempDir d;
  const std::string dir = d.str() + "/arm";
  const auto made = test::run_command(test::doblab_bin() + " simulate arm_gravity_hold --out " + dir);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const std::string why = test::error_of<RunDirError>([&] { read_run_directory(dir); });
  EXPECT_NE(why.find("a run of 2 axes (robot:): choose the joint with --axis 0..1"), std::string::npos) << why;
  EXPECT_NE(test::error_of<RunDirError>([&] { read_run_directory(dir, 2); }).find("--axis 2: the run has axes 0..1"),
            std::string::npos);
  const RunDirectory j1 = read_run_directory(dir, 1);
  ASSERT_EQ(j1.points.size(), 1000u);
  std::ifstream in(dir + "/trajectory.csv");
  std::string line;
  std::getline(in, line);
  std::size_t row = 0;
  while (std::getline(in, line)) {  // k,t,axis,q_ref,q,…: joint 1's q, in order
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.at(2) != "1") continue;
    EXPECT_EQ(j1.points.at(row).q, std::stod(f.at(4))) << "row " << row;
    ++row;
  }
  EXPECT_EQ(row, 1000u);
  ASSERT_TRUE(j1.scenario);
  EXPECT_FALSE(j1.scenario->robot);
  EXPECT_NEAR(j1.scenario->plant.inertia, 0.005 + 0.125 * 0.125 + 0.2 * 0.0625 + 0.002, 1e-15);  // M_22
  EXPECT_EQ(j1.summary["axis"], 1);
  EXPECT_EQ(replay_payload(j1, 1000)["meta"]["name"], "arm-gravity-hold joint 1");
}
