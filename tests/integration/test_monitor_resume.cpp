// A restarted monitor resumes the record (docs/design.md §6, monitor_crash/monitor_restart):
// the three nodes run as separate processes (spawned with an argv, as the launcher does); the
// monitor is killed with SIGKILL mid-run and a new one with the same argv plus --resume reopens
// the run directory; what it missed while down comes from the record writers' transient-local
// history. The lockstep trajectory must equal `doblab simulate` byte for byte.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "launch/shm_cleanup.hpp"
#include "core/scenario/config.hpp"
#include "core/rundir/run_identity.hpp"
#include "core/scenario/session.hpp"
#include "tests/integration/run_support.hpp"

extern char** environ;

using namespace doblab;
using namespace doblab::test;
using nlohmann::json;

namespace {

// A node process: spawned from an argv (no shell), stderr+stdout to a log; killed at the end of
// the test if still running.
class Node {
 public:
  Node(const std::string& program, const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> argv{program};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, program.c_str(), &fa, nullptr, c.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Node() {
    if (pid_ > 0 && !done_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  // Exit code (128 + signal when killed), or -1 if still running after `timeout`.
  int wait(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!done_ && std::chrono::steady_clock::now() < until) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        done_ = true;
        code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return done_ ? code_ : -1;
  }
  // SIGKILL, then its Fast DDS segment, which a killed process cannot remove (noted before).
  void kill_now() {
    cli::ShmOwnership shm;
    shm.observe({pid_});
    ::kill(pid_, SIGKILL);
    wait(std::chrono::seconds(10));
    if (done_) shm.clean(pid_);
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = -1;
};

std::size_t lines_in(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

}  // namespace

TEST(MonitorResume, KilledMonitorRestartedWithResumeGivesTheSimulateTrajectoryByteForByte) {
  TempDir run_dir, sim_dir, logs;
  const TestDomain domain;
  // 20 000 samples in batches of 1000: the record history (core/scenario/record_history.hpp, 2 s of
  // samples + 16 batches = 36 batches) holds the whole run, so the restart may take its time.
  const std::vector<std::string> sets{"--set", "duration=2", "--set", "network.telemetry_batch=1000",
                                      "--set", "network.domain=" + std::to_string(domain.id())};
  std::string sim_extra;
  for (std::size_t i = 0; i + 1 < sets.size(); i += 2) {
    if (sets[i + 1].rfind("network.domain", 0) != 0) sim_extra += " --set " + sets[i + 1];
  }
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), sim_extra).exit_code, 0);

  std::vector<std::string> common{"--config", fig6(), "--run-id", "00000000000005e1", "--match-timeout", "20"};
  common.insert(common.end(), sets.begin(), sets.end());
  std::vector<std::string> monitor_args = common;
  monitor_args.insert(monitor_args.end(), {"--out", run_dir.str()});
  const std::string log = logs.str() + "/nodes.log";

  auto monitor = std::make_unique<Node>(bin("doblab-monitor"), monitor_args, logs.str() + "/monitor1.log");
  Node controller(bin("doblab-controller"), common, log);
  Node plant(bin("doblab-plant"), common, log);
  ASSERT_GT(monitor->pid(), 0);
  ASSERT_GT(plant.pid(), 0);

  // Kill the monitor once it has written rows (the first batch), by its PID.
  const std::string traj = run_dir.str() + "/trajectory.csv";
  for (int i = 0; i < 600 && lines_in(traj) < 1001; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::size_t before = lines_in(traj);
  ASSERT_GE(before, 1001u) << read_text(logs.str() + "/monitor1.log") << read_text(log);
  monitor->kill_now();
  const std::size_t at_kill = lines_in(traj);

  std::vector<std::string> resume_args = monitor_args;
  resume_args.push_back("--resume");
  Node second(bin("doblab-monitor"), resume_args, logs.str() + "/monitor2.log");
  ASSERT_GT(second.pid(), 0);

  EXPECT_EQ(plant.wait(std::chrono::seconds(120)), 0) << read_text(log);
  EXPECT_EQ(controller.wait(std::chrono::seconds(30)), 0) << read_text(log);
  ASSERT_EQ(second.wait(std::chrono::seconds(30)), 0) << read_text(logs.str() + "/monitor2.log");
  const std::string second_log = read_text(logs.str() + "/monitor2.log");
  EXPECT_NE(second_log.find("doblab-monitor: resuming " + run_dir.str() + " after "), std::string::npos) << second_log;

  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", traj);
  const json s = read_json(run_dir.str() + "/summary.json");
  EXPECT_TRUE(s["complete"].get<bool>()) << s["missing"].dump();
  EXPECT_EQ(s["samples"], 20000);
  EXPECT_TRUE(s["deterministic"].get<bool>());
  const auto resumed = s["record"]["resumed_after_rows"].get<std::int64_t>();
  EXPECT_GE(resumed, 1000);  // the first monitor's rows were kept…
  EXPECT_LE(resumed, static_cast<std::int64_t>(at_kill) - 1);
  EXPECT_LT(resumed, 20000);  // …and the second one wrote the rest
  std::printf("monitor killed with %zu rows on disk; resumed after %lld rows; %lld duplicates from the history\n",
              at_kill - 1, static_cast<long long>(resumed), s["record"]["plant_duplicates"].get<long long>());
  EXPECT_EQ(lines_in(run_dir.str() + "/timing.csv"), 20001u);
  // Every event once: the end records came from the event history, deduped against events.jsonl.
  const std::string events = read_text(run_dir.str() + "/events.jsonl");
  std::size_t ends = 0;
  for (std::size_t at = events.find("\"kind\":\"end\""); at != std::string::npos; at = events.find("\"kind\":\"end\"", at + 1)) ++ends;
  EXPECT_EQ(ends, 2u) << events;
  EXPECT_EQ(s["plant"]["samples"], 20000);
  expect_nothing_left(domain);
}

// The same through the fault timeline: `doblab run` kills the monitor at its monitor_crash sample
// and restarts it with --resume at monitor_restart; the plant holds simulated time at both, and
// the record writers' history (sized from this timeline) carries the samples in between.
TEST(MonitorResume, MonitorCrashAndRestartInTheTimelineKeepTheRecordBitForBit) {
  TempDir run_dir, sim_dir, cfg_dir;
  const TestDomain domain;
  const std::string cfg = cfg_dir.str() + "/monitor_restart.yaml";
  {
    std::ofstream f(cfg);
    f << read_text(fig6()) << "\nfaults:\n  - {kind: monitor_crash, at: 0.3}\n  - {kind: monitor_restart, at: 0.6}\n";
  }
  ASSERT_EQ(doblab_simulate(cfg, sim_dir.str(), "--set duration=1").exit_code, 0);
  const auto run = doblab_run(cfg, run_dir.str(), domain, "--set duration=1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const json s = read_json(run_dir.str() + "/summary.json");
  EXPECT_TRUE(s["complete"].get<bool>()) << s["missing"].dump();
  EXPECT_EQ(s["samples"], 10000);
  EXPECT_TRUE(s["deterministic"].get<bool>());
  // The first monitor recorded up to the crash (k = 3000, less what was still in flight); the
  // second one resumed there and got 3000…5999 from the history while it was down.
  const auto resumed = s["record"]["resumed_after_rows"].get<std::int64_t>();
  EXPECT_GE(resumed, 100);
  EXPECT_LE(resumed, 3000);
  EXPECT_EQ(lines_in(run_dir.str() + "/timing.csv"), 10001u);
  expect_nothing_left(domain);
}

// --resume continues only this session's record: a directory whose run.json names another run
// (here a simulate of another scenario) or whose rows are not k = 0, 1, 2, … within the run is
// refused with exit 2 before the monitor joins anything (it spliced such records before).
TEST(MonitorResume, AForeignOrBrokenRecordIsRefused) {
  TempDir foreign, broken;
  const TestDomain domain;
  ASSERT_EQ(doblab_simulate(fig6(), foreign.str(), "--set duration=0.05 --set controller.alpha=30").exit_code, 0);
  const std::string run_id = "00000000000005e2";
  const std::vector<std::string> args{"--config", fig6(), "--run-id", run_id, "--match-timeout", "5", "--resume",
                                      "--set", "network.domain=" + std::to_string(domain.id())};
  auto monitor_into = [&](const std::string& dir) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", dir});
    Node m(bin("doblab-monitor"), a, dir + "/monitor.log");
    const int code = m.wait(std::chrono::seconds(30));
    return std::make_pair(code, read_text(dir + "/monitor.log"));
  };
  const auto [code, log] = monitor_into(foreign.str());
  EXPECT_EQ(code, 2) << log;
  EXPECT_NE(log.find("--resume refused: " + foreign.str() + "/run.json names run null, this session is " + run_id),
            std::string::npos) << log;

  // This session's identity, but a row far beyond the run.
  const Scenario s = load_scenario(fig6(), {"network.domain=" + std::to_string(domain.id())});
  write_run_identity(broken.str(), s, run_id, runtime::digest_of(runtime::canonical_text(s)));
  const std::string text = read_text(foreign.str() + "/trajectory.csv");
  const std::string header = text.substr(0, text.find('\n') + 1);
  const std::string row0 = text.substr(header.size(), text.find('\n', header.size()) + 1 - header.size());
  const std::string rest = row0.substr(row0.find(','));  // the row without its k
  std::ofstream(broken.str() + "/trajectory.csv") << header << row0 << "1000000000" << rest << "1" << rest;
  std::ofstream(broken.str() + "/timing.csv")
      << "k,t,command_latency_us,plant_period_error_us,controller_period_error_us,compute_us,deadline_miss,watchdog,"
         "late,controller_sample\n0,0,1,0,0,1,0,0,0,1\n1,0.0001,1,0,0,1,0,0,0,1\n1000000000,100000,1,0,0,1,0,0,0,1\n";
  const auto [code2, log2] = monitor_into(broken.str());
  EXPECT_EQ(code2, 2) << log2;
  EXPECT_NE(log2.find("trajectory.csv: row 2 has k 1000000000, expected 1"), std::string::npos) << log2;
}
