// Sessions and trust (docs/design.md §3) with real processes over Fast DDS: a rogue participant that
// joins the run's partition and forges every kind of sample, two runs on one domain, idle
// outside participants, a stopped controller in lockstep, a killed monitor, mismatched nodes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "launch/shm_cleanup.hpp"
#include "core/rundir/run_output.hpp"
#include "tests/integration/run_support.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"
#include "session/session_link.hpp"

using namespace doblab;
using namespace doblab::test;
using nlohmann::json;

namespace {

// A stranger on the domain: reads the session announcement, then joins the run's partition with
// writers on every loop topic and the event topic (the worst case short of DDS Security).
struct Rogue {
  transport::Participant lobby;
  msg::Session session;
  std::unique_ptr<transport::Participant> dds;
  std::unique_ptr<transport::StateWriter> state;
  std::unique_ptr<transport::CommandWriter> command;
  std::unique_ptr<transport::EventWriter> event;

  Rogue(int domain, TimingMode mode, double ts) : lobby(domain, "loopback", "rogue-lobby") {
    std::vector<msg::Session> live;
    for (int i = 0; i < 60 && live.empty(); ++i) live = transport::read_sessions(lobby, std::chrono::milliseconds(500));
    if (live.empty()) return;
    session = live.front();
    dds = std::make_unique<transport::Participant>(domain, "loopback", "rogue", "", session.partition());
    state = std::make_unique<transport::StateWriter>(*dds, transport::StateTopic::name, transport::loop_writer_qos(mode, ts));
    command = std::make_unique<transport::CommandWriter>(*dds, transport::CommandTopic::name, transport::loop_writer_qos(mode, ts));
    event = std::make_unique<transport::EventWriter>(*dds, transport::EventTopic::name, transport::EventTopic::writer_qos(Scenario{}));
  }
  bool joined() const { return dds != nullptr; }

  void forge_state(std::int64_t k, double q) {
    msg::State st;
    st.axis(0);
    st.k(k);
    st.t_k(0.0);
    st.q(q);
    st.v(0.0);
    st.stamp_ns(0);
    state->write(st);
  }
  void forge_command(std::int64_t k, double current, std::uint32_t axis = 0) {
    msg::Command c;
    c.axis(axis);
    c.k(k);
    c.current(current);
    c.state_stamp_ns(0);
    c.stamp_ns(transport::monotonic_ns());
    command->write(c);
  }
  // The whole repertoire, spread over about a second; then a flood of invalid commands.
  void attack(int flood) {
    forge_state(-1, 0.0);
    forge_state(1'000'000'000'000LL, 0.0);
    forge_state(INT64_MIN, 0.0);
    transport::publish_event(*event, 0, "plant", "end", 0, "{\"samples\": 1}");
    for (int i = 0; i < 100; ++i) {
      forge_state(i, std::numeric_limits<double>::quiet_NaN());  // NaN with a recent k
      forge_command(i, 5.0);                                      // plausible commands
      forge_command(i + 1, 0.5);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    for (int i = 0; i < flood; ++i) forge_command(i % 2 ? -1 : 7, i % 2 ? 1.0 : std::numeric_limits<double>::quiet_NaN(), i % 3);
    transport::publish_event(*event, 0, "plant", "end", 0, "{\"samples\": 2}");
  }
};

}  // namespace

TEST(Sessions, RogueInThePartitionChangesNothingLockstep) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const std::string extra = "--set duration=2";
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), extra).exit_code, 0);
  CommandResult run;
  std::thread launcher([&] { run = doblab_run(fig6(), run_dir.str(), domain, extra); });
  {
    Rogue rogue(domain, TimingMode::lockstep, 1e-4);
    ASSERT_TRUE(rogue.joined());
    rogue.attack(50'000);
    launcher.join();
  }
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  const json s = read_json(run_dir.str() + "/summary.json");
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_TRUE(s["deterministic"].get<bool>());
  EXPECT_EQ(s["samples"], 20000);
  // The forgeries that reached the nodes were counted as foreign, nothing else.
  EXPECT_GT(s["plant"]["rejected_by_reason"]["foreign"].get<int>(), 0);
  EXPECT_EQ(s["plant"]["rejected_commands"], s["plant"]["rejected_by_reason"]["foreign"]);
  EXPECT_GT(s["controller"]["rejected_by_reason"]["foreign"].get<int>(), 0);
  EXPECT_EQ(s["controller"]["rejected_states"], s["controller"]["rejected_by_reason"]["foreign"]);
  EXPECT_GT(s["foreign_samples"].get<int>(), 0);  // the monitor saw the forged end events
  EXPECT_EQ(s["controller"]["steps"], 20000);      // the forged `end` did not stop it
  expect_nothing_left(domain);
}

TEST(Sessions, RogueInThePartitionRealtimeStaysStable) {
  TempDir dir;
  const TestDomain domain;
  CommandResult run;
  std::thread launcher([&] {
    run = doblab_run(fig6(), dir.str(), domain, "--set mode=realtime --set sample_time=1e-3 --set duration=5");
  });
  {
    Rogue rogue(domain, TimingMode::realtime, 1e-3);
    ASSERT_TRUE(rogue.joined());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    rogue.attack(50'000);
    launcher.join();
  }
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_GT(s["plant"]["rejected_by_reason"]["foreign"].get<int>(), 0);
  EXPECT_EQ(s["plant"]["rejected_commands"].get<std::int64_t>(),
            s["plant"]["rejected_by_reason"]["foreign"].get<std::int64_t>());
  EXPECT_FALSE(s["diverged"].get<bool>());
  EXPECT_GE(s["controller"]["steps"].get<int>(), 4900) << s["controller"].dump();
  const auto rows = read_trajectory_csv(dir.str() + "/trajectory.csv");
  ASSERT_EQ(rows.size(), 5000u);
  for (const auto& r : rows) {
    ASSERT_TRUE(std::isfinite(r.current_applied) && std::abs(r.q) < 2.0)
        << "k=" << r.k << " q=" << r.q << " I=" << r.current_applied << "\n" << s.dump() << read_text(dir.str() + "/events.jsonl");
  }
  EXPECT_NEAR(rows.back().q, 1.0, 0.02) << s["plant"].dump();
  expect_nothing_left(domain);
}

TEST(Sessions, TwoRunsOnOneDomainEachEqualTheirOwnSimulate) {
  TempDir a_run, a_sim, b_run, b_sim;
  const TestDomain domain;
  const std::string a = "--set duration=0.6", b = "--set duration=0.6 --set controller.reference.amplitude=0.4";
  ASSERT_EQ(doblab_simulate(fig6(), a_sim.str(), a).exit_code, 0);
  ASSERT_EQ(doblab_simulate(fig6(), b_sim.str(), b).exit_code, 0);
  CommandResult ra, rb;
  std::thread ta([&] { ra = doblab_run(fig6(), a_run.str(), domain, a); });
  std::thread tb([&] { rb = doblab_run(fig6(), b_run.str(), domain, b); });
  ta.join();
  tb.join();
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  expect_same_trajectory(a_sim.str() + "/trajectory.csv", a_run.str() + "/trajectory.csv");
  expect_same_trajectory(b_sim.str() + "/trajectory.csv", b_run.str() + "/trajectory.csv");
  EXPECT_NE(read_json(a_run.str() + "/summary.json")["run_id"], read_json(b_run.str() + "/summary.json")["run_id"]);
  // Each launcher says that another session shares its domain.
  const std::string warn = "warning: another session is live on domain " + std::to_string(domain);
  EXPECT_TRUE(ra.output.find(warn) != std::string::npos || rb.output.find(warn) != std::string::npos)
      << ra.output << rb.output;
  expect_nothing_left(domain);
}

// The progress travels on doblab/progress (session partition, best-effort); the Session
// with the scenario text is published at the start and when it finishes, not with every k.
TEST(Sessions, ProgressHasItsOwnTopicAndTheSessionIsPublishedTwice) {
  TempDir dir;
  const TestDomain domain;
  CommandResult run;
  std::thread launcher([&] {
    run = doblab_run(fig6(), dir.str(), domain, "--set mode=realtime --set sample_time=1e-3 --set duration=3");
  });
  transport::Participant watcher(domain, "loopback", "progress-watcher", "", transport::kEverySession);
  transport::SessionReader sessions(watcher, transport::SessionTopic::name, transport::SessionTopic::reader_qos(), nullptr,
                                    transport::Scope::default_partition);
  transport::ProgressReader progress(watcher, transport::ProgressTopic::name, transport::ProgressTopic::reader_qos(64));
  std::vector<msg::Session> announced;
  std::vector<msg::Progress> got;
  std::string runs_out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < end) {
    msg::Session a;
    while (sessions.take(a)) announced.push_back(a);
    msg::Progress g;
    while (progress.take(g)) got.push_back(g);
    if (runs_out.empty() && !got.empty() && got.back().k() > 500) {  // mid-run: what `doblab runs` shows
      runs_out = run_command("timeout 20 " + doblab_bin() + " runs --domain " + std::to_string(domain) + " --wait 1").output;
    }
    if (!announced.empty() && announced.back().state() == "finished") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  launcher.join();
  msg::Progress g;  // the last progress may come after the last Session (two writers)
  while (progress.take(g)) got.push_back(g);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string id = read_json(dir.str() + "/summary.json")["run_id"].get<std::string>();
  ASSERT_EQ(announced.size(), 2u) << "the Session is published at the start and when it finishes, nothing between";
  EXPECT_EQ(runtime::run_id_text(announced[0].run_id()), id);
  EXPECT_EQ(announced[0].state(), "running");
  EXPECT_EQ(announced[0].k(), 0);
  EXPECT_EQ(announced[1].state(), "finished");
  EXPECT_GE(announced[1].k(), 2999);
  EXPECT_EQ(announced[1].scenario(), announced[0].scenario());
  // Every 2 ms for 3 s: ~1500 samples (best-effort: a few may be lost); k never goes back.
  ASSERT_GT(got.size(), 500u);
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_GE(got[i].k(), got[i - 1].k()) << i;
    EXPECT_EQ(got[i].run_id(), got[0].run_id());
  }
  EXPECT_EQ(runtime::run_id_text(got[0].run_id()), id);
  EXPECT_EQ(got.back().state(), "finished");
  EXPECT_EQ(got.back().k(), announced[1].k());
  // `doblab runs` read the progress from the session's partition: its K column is past 0.
  const auto line = runs_out.find(id);
  ASSERT_NE(line, std::string::npos) << runs_out;
  long long k = -1, n = -1;
  ASSERT_EQ(std::sscanf(runs_out.c_str() + line + id.size(), " realtime %lld/%lld", &k, &n), 2) << runs_out;
  EXPECT_GT(k, 500) << runs_out;
  EXPECT_EQ(n, 3000);
  expect_nothing_left(domain);
}

TEST(Sessions, SixteenIdleParticipantsDoNotStopARun) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  std::vector<std::unique_ptr<transport::Participant>> idle;
  for (int i = 0; i < 16; ++i) {
    idle.push_back(std::make_unique<transport::Participant>(domain, "loopback", "idle-" + std::to_string(i)));
  }
  const std::string extra = "--set duration=0.3";
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), extra).exit_code, 0);
  const auto run = doblab_run(fig6(), run_dir.str(), domain, extra + " --match-timeout 20");
  ASSERT_EQ(run.exit_code, 0) << run.output << read_text(run_dir.str() + "/summary.json")
                              << read_text(run_dir.str() + "/events.jsonl") << read_text(run_dir.str() + "/plant.log");
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  idle.clear();
  expect_nothing_left(domain);
}

namespace {
// Stops the launcher's controller (SIGSTOP) once the run is under way, for `pause`, then
// continues it.
void pause_controller(int domain, std::chrono::milliseconds after, std::chrono::milliseconds pause) {
  const std::string pid = wait_for_pid("doblab-controller .*network.domain=" + std::to_string(domain) + "( |$)");
  ASSERT_FALSE(pid.empty());
  std::this_thread::sleep_for(after);
  ASSERT_EQ(::kill(std::stoi(pid), SIGSTOP), 0);
  std::this_thread::sleep_for(pause);
  ASSERT_EQ(::kill(std::stoi(pid), SIGCONT), 0);
}
}  // namespace

TEST(Sessions, LockstepWaitsForAStoppedControllerBitForBit) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const std::string extra = "--set duration=3";
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), extra).exit_code, 0);
  CommandResult run;
  std::thread launcher([&] { run = doblab_run(fig6(), run_dir.str(), domain, extra); });
  pause_controller(domain, std::chrono::milliseconds(1200), std::chrono::milliseconds(500));
  launcher.join();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(run_dir.str() + "/summary.json");
  ASSERT_TRUE(s["deterministic"].get<bool>()) << read_text(run_dir.str() + "/events.jsonl");
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  EXPECT_EQ(s["timing"]["deadline_misses"], 0);
  EXPECT_EQ(s["plant"]["watchdog_trips"], 0);
  expect_nothing_left(domain);
}

TEST(Sessions, ControllerStoppedLongerThanTheLeaseTripsAndRecovers) {
  TempDir dir;
  const TestDomain domain;
  CommandResult run;
  std::thread launcher([&] { run = doblab_run(fig6(), dir.str(), domain, "--set duration=3"); });
  pause_controller(domain, std::chrono::milliseconds(1200), std::chrono::milliseconds(3500));
  launcher.join();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_FALSE(s["deterministic"].get<bool>());
  EXPECT_TRUE(s["complete"].get<bool>());
  EXPECT_EQ(s["samples"], 30000);
  EXPECT_EQ(s["plant"]["watchdog_trips"], 1);
  EXPECT_EQ(s["plant"]["watchdog_recoveries"], 1);
  EXPECT_GT(s["plant"]["commands_given_up"].get<int>(), 20);
  const std::string events = read_text(dir.str() + "/events.jsonl");
  for (const char* kind : {"\"peer_lost\"", "\"watchdog_trip\"", "\"peer_back\"", "\"watchdog_recover\""}) {
    EXPECT_NE(events.find(kind), std::string::npos) << kind << "\n" << events;
  }
  // After the recovery the loop regulates again.
  const auto rows = read_trajectory_csv(dir.str() + "/trajectory.csv");
  ASSERT_EQ(rows.size(), 30000u);
  EXPECT_NE(rows.back().current_applied, 0.0);
  expect_nothing_left(domain);
}

TEST(Sessions, KilledMonitorIsReportedAndTheRecordSaysWhatIsMissing) {
  TempDir dir;
  const TestDomain domain;
  const auto run = doblab_run(fig6(), dir.str(), domain, "--kill monitor@0.2");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("killed doblab-monitor"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("plant=exit code 0 (killed by --kill)"), std::string::npos) << run.output;
  const json s = read_json(dir.str() + "/summary.json");
  EXPECT_FALSE(s["complete"].get<bool>());
  ASSERT_TRUE(s["missing"].is_array());
  EXPECT_NE(s["missing"].dump().find("trajectory.csv"), std::string::npos) << s.dump();
  EXPECT_EQ(s["plant"]["samples"], 10000);  // the end records still came over DDS
  EXPECT_EQ(s["controller"]["steps"], 10000);
  EXPECT_TRUE(std::filesystem::exists(dir.str() + "/scenario.resolved.yaml"));
  EXPECT_EQ(read_json(dir.str() + "/run.json")["run_id"], s["run_id"]);
  expect_nothing_left(domain);
}

TEST(Sessions, NodesOfAnotherScenarioOrASecondPlantExit2) {
  const TestDomain domain;
  const std::string d = " --set network.domain=" + std::to_string(domain) + " --run-id 00000000000000ab";
  // The plant owns session ab; it waits for peers in the background.
  CommandResult plant;
  std::thread t([&] {
    plant = run_command("timeout 60 " + bin("doblab-plant") + " --config " + fig6() + d + " --match-timeout 8");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto ctrl = run_command("timeout 60 " + bin("doblab-controller") + " --config " + fig6() + d +
                                " --set controller.dob.bandwidth=1200 --match-timeout 5");
  EXPECT_EQ(ctrl.exit_code, 2) << ctrl.output;
  EXPECT_NE(ctrl.output.find("first difference at 'controller.dob.bandwidth': ours 1200.0, the plant's 1000.0"),
            std::string::npos)
      << ctrl.output;
  const auto second = run_command("timeout 60 " + bin("doblab-plant") + " --config " + fig6() + d + " --match-timeout 5");
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("another plant already owns session 00000000000000ab"), std::string::npos)
      << second.output;
  t.join();
  EXPECT_EQ(plant.exit_code, 3) << plant.output;  // no controller of its scenario joined
  expect_nothing_left(domain);
}

TEST(Sessions, AProfileWithoutTheDoblabParticipantIsExit2) {
  TempDir dir;
  const std::string profile = dir.str() + "/other.xml";
  {
    std::ofstream f(profile);
    f << "<?xml version=\"1.0\"?><dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
         "<participant profile_name=\"something_else\" is_default_profile=\"true\"><rtps/></participant>"
         "</profiles></dds>\n";
  }
  for (const char* node : {"doblab-plant", "doblab-controller", "doblab-monitor"}) {
    const auto r = run_command("timeout 30 " + bin(node) + " --config " + fig6() + " --run-id 1 --set network.profile=" +
                               profile + " --match-timeout 1");
    EXPECT_EQ(r.exit_code, 2) << node << ": " << r.output;
    EXPECT_NE(r.output.find(profile + ": has no participant profile named 'doblab_participant'"), std::string::npos)
        << node << ": " << r.output;
  }
}

// Realtime, 1 kHz, 2 samples of injected command delay: a normal experiment, not 100 % misses.
// The latency includes the injected 2 ms; the miss rate stays of the order of the undelayed run's;
// with hold_previous no command is discarded as late and the watchdog never trips.
TEST(Sessions, RealtimeInjectedCommandDelayIsAnExperimentNotAFailure) {
  const TestDomain domain;
  // Gains for which the 1 kHz loop with 2 ms of delay is stable (analyze: max|pole| 0.990).
  const std::string rt = "--set mode=realtime --set sample_time=1e-3 --set duration=3"
                         " --set controller.dob.bandwidth=200 --set controller.pd.kp=400 --set controller.pd.kd=20";
  TempDir plain_dir;
  ASSERT_EQ(doblab_run(fig6(), plain_dir.str(), domain, rt).exit_code, 0);
  // The same machine at the same time without the delay: the yardstick for misses, late
  // commands and watchdog trips (a loaded VM stalls for tens of ms now and then).
  const json plain = read_json(plain_dir.str() + "/summary.json");
  const double plain_misses = plain["timing"]["deadline_miss_pct"].get<double>();
  const int plain_late = plain["plant"]["commands_late"].get<int>();
  const int plain_trips = plain["plant"]["watchdog_trips"].get<int>();
  for (const char* policy : {"apply_late", "hold_previous"}) {
    TempDir dir;
    const auto run = doblab_run(fig6(), dir.str(), domain,
                                rt + " --set network.command_delay.samples=2 --set realtime.late_policy=" + policy);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const json s = read_json(dir.str() + "/summary.json");
    const json& t = s["timing"];
    EXPECT_GE(t["command_latency_us"]["p50"].get<double>(), 2000.0) << policy;
    EXPECT_LT(t["command_latency_us"]["p50"].get<double>(), 3000.0) << policy;
    // Of the same order as without the delay (before the fix: 100 % misses, every command late,
    // the watchdog tripped at k = 19); generous because a loaded VM's stalls come and go.
    EXPECT_LE(t["deadline_miss_pct"].get<double>(), std::max(15.0, 3.0 * plain_misses + 5.0)) << policy << ": " << t.dump();
    EXPECT_LE(s["plant"]["watchdog_trips"].get<int>(), plain_trips + 5) << policy;
    EXPECT_LE(s["plant"]["commands_late"].get<int>(), std::max(300, 3 * plain_late + 150)) << policy;
    EXPECT_FALSE(s["diverged"].get<bool>());
  }
  expect_nothing_left(domain);
}

namespace {
// Two busy-looping processes for the length of a test, ended by pid.
struct CpuHogs {
  std::vector<pid_t> pids;
  CpuHogs() {
    for (int i = 0; i < 2; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::alarm(600);  // bounded even if the test dies
        volatile unsigned long x = 0;
        for (;;) x = x + 1;
      }
      if (pid > 0) pids.push_back(pid);
    }
  }
  ~CpuHogs() {
    for (pid_t p : pids) {
      ::kill(p, SIGKILL);
      ::waitpid(p, nullptr, 0);
    }
  }
};
}  // namespace

TEST(Sessions, LockstepIsBitForBitOnALoadedMachine) {
  TempDir run_dir, sim_dir;
  const TestDomain domain;
  const std::string extra =
      "--set network.command_delay.fraction=0.5 --set network.loss.command=0.05 --set network.loss.state=0.02";
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), extra).exit_code, 0);
  CpuHogs hogs;
  ASSERT_EQ(hogs.pids.size(), 2u);
  const auto run = doblab_run(fig6(), run_dir.str(), domain, extra);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const json s = read_json(run_dir.str() + "/summary.json");
  ASSERT_TRUE(s["deterministic"].get<bool>()) << read_text(run_dir.str() + "/events.jsonl");
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", run_dir.str() + "/trajectory.csv");
  expect_nothing_left(domain);
}

TEST(Sessions, NodesStopWhenTheLauncherIsKilled) {
  TempDir dir;
  const TestDomain domain;
  std::thread launcher([&] {
    doblab_run(fig6(), dir.str(), domain, "--set mode=realtime --set sample_time=1e-3 --set duration=60");
  });
  const std::string pid =
      wait_for_pid(std::string("^").append(doblab_bin()) + " run .*network.domain=" + std::to_string(domain) + "( |$)");
  ASSERT_FALSE(pid.empty());
  ASSERT_FALSE(wait_for_pid("doblab-plant .*network.domain=" + std::to_string(domain) + "( |$)").empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  // The Fast DDS shared-memory segments each process holds now (launch/shm_cleanup). The nodes
  // remove theirs when they stop; the launcher holds none (its participant has no SHM
  // transport), so its SIGKILL leaves nothing behind.
  const pid_t launcher_pid = std::stoi(pid);
  std::vector<pid_t> nodes;
  for (const char* node : {"plant", "controller", "monitor"}) {
    const std::string p = wait_for_pid(std::string("doblab-") + node + " .*network.domain=" + std::to_string(domain) + "( |$)");
    if (!p.empty()) nodes.push_back(std::stoi(p));
  }
  cli::ShmOwnership shm;
  shm.observe(nodes);
  shm.observe({launcher_pid});
  ASSERT_EQ(::kill(launcher_pid, SIGKILL), 0);
  launcher.join();
  // Each node saw its parent die (PR_SET_PDEATHSIG → SIGTERM) and stopped cleanly.
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    gone = run_command("pgrep -f 'network.domain=" + std::to_string(domain) + "( |$)'").exit_code != 0;
  }
  EXPECT_TRUE(gone) << run_command("pgrep -af 'network.domain=" + std::to_string(domain) + "( |$)'").output;
  // a segment and its lock (a port's files are shared with the other listeners of the port)
  const auto segment_files = [](const std::string& lock) {
    const auto files = cli::shm_files_of_lock(lock);
    return files.size() == 2 ? files : std::vector<std::string>{};
  };
  EXPECT_EQ(nodes.size(), 3u);
  for (pid_t n : nodes) {
    for (const std::string& lock : shm.owned(n)) {
      for (const auto& f : segment_files(lock)) EXPECT_FALSE(std::filesystem::exists("/dev/shm/" + f)) << n << ": " << f;
    }
  }
  EXPECT_TRUE(shm.owned(launcher_pid).empty()) << "the launcher held a segment: " << shm.owned(launcher_pid).front();
  shm.clean(launcher_pid);  // should it ever hold one: exactly that one, never `fastdds shm clean`
}

TEST(Sessions, OneRunPerOutputDirectoryAndStrictKillSpecs) {
  TempDir dir;
  const TestDomain domain;
  CommandResult first;
  std::thread launcher([&] { first = doblab_run(fig6(), dir.str(), domain, "--set duration=2"); });
  ASSERT_FALSE(wait_for_pid("doblab-plant .*network.domain=" + std::to_string(domain) + "( |$)").empty());
  const auto second = doblab_run(fig6(), dir.str(), domain, "--set duration=0.1");
  launcher.join();
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("another doblab run or simulate is writing into " + dir.str()), std::string::npos)
      << second.output;
  EXPECT_EQ(first.exit_code, 0) << first.output;
  for (const char* bad : {"'plant@ 0.01'", "monitor@0.1 --no-monitor", "robot@0.1", "plant@-1", "plant@abc"}) {
    const auto r = run_command(doblab_bin() + " run " + fig6() + " --out " + dir.str() + "/x --kill " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--kill"), std::string::npos) << bad << ": " << r.output;
  }
  expect_nothing_left(domain);
}

// The multi-host workflow on one host: `doblab run --nodes plant` here and
// `doblab run --nodes controller,monitor` "there" join one session; the record equals simulate.
TEST(Sessions, NodesSplitOverTwoLaunchersJoinOneSession) {
  TempDir plant_dir, rest_dir, sim_dir;
  const TestDomain domain;
  const std::string extra = "--set duration=0.5";
  ASSERT_EQ(doblab_simulate(fig6(), sim_dir.str(), extra).exit_code, 0);
  CommandResult plant;
  std::thread t([&] { plant = doblab_run(fig6(), plant_dir.str(), domain, extra + " --nodes plant"); });
  ASSERT_FALSE(wait_for_pid("doblab-plant .*network.domain=" + std::to_string(domain) + "( |$)").empty());
  const auto rest = doblab_run(fig6(), rest_dir.str(), domain, extra + " --nodes controller,monitor");
  t.join();
  ASSERT_EQ(plant.exit_code, 0) << plant.output;
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  expect_same_trajectory(sim_dir.str() + "/trajectory.csv", rest_dir.str() + "/trajectory.csv");
  EXPECT_EQ(read_json(plant_dir.str() + "/run.json")["run_id"], read_json(rest_dir.str() + "/run.json")["run_id"]);
  const json p = read_json(plant_dir.str() + "/summary.json");  // the plant's host: end records only
  EXPECT_FALSE(p["monitor"].get<bool>());
  EXPECT_EQ(p["plant"]["samples"], 5000);
  EXPECT_TRUE(p["complete"].get<bool>());
  expect_nothing_left(domain);
}

// Peers that never appear are exit 3, as documented (both were 1): a match timeout too short
// for any controller, and `--nodes monitor` with no session on the domain.
TEST(Sessions, PeersThatNeverAppearAreExitThree) {
  TempDir a, b;
  const TestDomain domain;
  const auto r1 = doblab_run(fig6(), a.str(), domain, "--match-timeout 1e-9", 60);
  EXPECT_EQ(r1.exit_code, 3) << r1.output;
  EXPECT_NE(r1.output.find("joined the session within 1e-09 s"), std::string::npos) << r1.output;
  const auto r2 = doblab_run(fig6(), b.str(), domain, "--nodes monitor --match-timeout 2", 60);
  EXPECT_EQ(r2.exit_code, 3) << r2.output;
  EXPECT_NE(r2.output.find("no doblab session on domain " + std::to_string(domain.id())), std::string::npos) << r2.output;
  expect_nothing_left(domain);
}
