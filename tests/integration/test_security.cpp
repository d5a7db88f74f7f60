// DDS Security mode (docs/design.md §10, docs/security.md) with real processes: a PKI made by
// scripts/make-pki.sh in a temporary directory; a secure lockstep `doblab run` equals `simulate`
// bit for bit while two strangers on the same domain — one without credentials, one with a
// certificate of another CA — read and forge in the run's partition and get nothing through;
// the monitor's permissions refuse a command writer; bad PKI inputs exit 2 naming the file.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "tests/integration/run_support.hpp"
#include "transport/qos.hpp"
#include "transport/records.hpp"

extern char** environ;

using namespace doblab;
using namespace doblab::test;
namespace fs = std::filesystem;

namespace {

struct Spawned {
  int code = -1;  // exit code; -1: killed by a signal or by the time bound
  std::string out;
};

// argv without a shell, stdout + stderr into a file, killed after `seconds`.
Spawned spawn_argv(std::vector<std::string> words, const fs::path& log, int seconds = 60) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  Spawned r;
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.out = "TIMED OUT\n";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.out += read_text(log.string());
  return r;
}

Spawned make_pki(const fs::path& dir, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{std::string(DOBLAB_SOURCE_DIR) + "/scripts/make-pki.sh", dir.string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return spawn_argv(argv, dir.string() + ".make-pki.log");
}

// The PKI of the whole suite (made once: ~2 s each) and a foreign CA's.
struct Pki {
  TempDir tmp;
  fs::path ours, foreign;
  std::string error;
  Pki() {
    ours = tmp.path / "pki";
    foreign = tmp.path / "foreign-pki";
    const Spawned a = make_pki(ours), b = make_pki(foreign, {"--ca-name", "stranger CA"});
    if (a.code != 0 || b.code != 0) error = a.out + b.out;
  }
};
Pki& pki() {
  static Pki p;
  return p;
}

SecurityParams secure(const fs::path& dir) { return SecurityParams{true, dir.string()}; }

std::vector<std::string> security_set(const fs::path& dir) {
  return {"--set", "network.security.enabled=true", "--set", "network.security.pki_dir=" + dir.string()};
}

// A stranger in the run's partition: reads state and session, forges commands. It counts what
// it matched and received.
struct Stranger {
  transport::Participant dds;
  transport::StateReader state;
  transport::SessionReader session;
  transport::CommandWriter command;
  Stranger(int domain, const std::string& name, const std::string& partition, std::optional<transport::Credentials> c)
      : dds(domain, "loopback", name, "", partition, std::move(c)),
        state(dds, transport::StateTopic::name, transport::loop_reader_qos(TimingMode::lockstep, 1e-4)),
        session(dds, transport::SessionTopic::name, transport::SessionTopic::reader_qos(), nullptr,
                transport::Scope::default_partition),
        command(dds, transport::CommandTopic::name, transport::loop_writer_qos(TimingMode::lockstep, 1e-4)) {}
  int received = 0;
  int max_matched = 0;
  void step(std::int64_t k) {
    msg::Command c;  // a plausible command for a plausible k: it would change the trajectory
    c.axis(0);
    c.k(k);
    c.current(3.0);
    c.stamp_ns(transport::monotonic_ns());
    command.write(c);
    msg::State s;
    while (state.take(s)) ++received;
    msg::Session m;
    while (session.take(m)) ++received;
    max_matched = std::max({max_matched, state.matched(), session.matched(), command.matched()});
  }
};

}  // namespace

TEST(Security, MakePkiIsIdempotentAndValidatesNames) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  const fs::path d = pki().ours;
  for (const char* f : {"ca.cert.pem", "governance.p7s", "plant.cert.pem", "plant.key.pem", "plant.permissions.p7s",
                        "controller.permissions.p7s", "monitor.permissions.p7s", "launcher.permissions.p7s"}) {
    EXPECT_TRUE(fs::is_regular_file(d / f)) << f;
  }
  const std::string before = read_text((d / "plant.cert.pem").string()) + read_text((d / "plant.permissions.p7s").string());
  const Spawned again = make_pki(d);
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("is up to date (nothing changed)"), std::string::npos) << again.out;
  EXPECT_EQ(before, read_text((d / "plant.cert.pem").string()) + read_text((d / "plant.permissions.p7s").string()));
  // The subject in the grant is the certificate's, RFC 2253.
  EXPECT_NE(read_text((d / "plant.permissions.xml").string()).find("<subject_name>CN=plant,O=doblab</subject_name>"),
            std::string::npos);
  const Spawned bad = make_pki(pki().tmp.path / "bad", {"--nodes", "plant,Bad Name"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("node name 'Bad Name'"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(pki().tmp.path / "bad" / "ca.cert.pem"));  // validated before anything is written
  const Spawned role = make_pki(pki().tmp.path / "bad", {"--nodes", "standby:pilot"});
  EXPECT_EQ(role.code, 2) << role.out;
}

TEST(Security, SecureLockstepRunEqualsSimulateWhileStrangersGetNothing) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  TestDomain domain;
  TempDir dir;
  const std::string run_id = "5ec0000000000001";
  const std::string partition = runtime::partition_of(*runtime::parse_run_id(run_id));
  // Strangers first, so that they are there from the run's first sample.
  Stranger bare(domain, "stranger-bare", partition, std::nullopt);
  Stranger foreign(domain, "stranger-foreign", partition, transport::credentials(secure(pki().foreign), "controller"));
  std::vector<std::string> argv{doblab_bin(), "run", fig6(), "--out", dir.str() + "/run", "--run-id", run_id,
                                "--match-timeout", "20", "--set", "network.domain=" + std::to_string(domain.id()),
                                "--set", "duration=0.2"};
  for (const auto& a : security_set(pki().ours)) argv.push_back(a);
  std::atomic<bool> done{false};
  Spawned run;
  std::thread t([&] {
    run = spawn_argv(argv, dir.path / "run.log", 120);
    done = true;
  });
  std::int64_t k = 0;
  for (int i = 0; i < 60000 && !done; ++i) {  // ≤ 60 s; the thread's bound is 120 s
    bare.step(k % 2000);
    foreign.step(k % 2000);
    ++k;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  t.join();
  ASSERT_EQ(run.code, 0) << run.out;
  const auto sim = doblab_simulate(fig6(), dir.str() + "/sim", "--set duration=0.2");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  // Bit for bit: not one forged command reached the plant.
  expect_same_trajectory(dir.str() + "/run/trajectory.csv", dir.str() + "/sim/trajectory.csv");
  EXPECT_GT(k, 100);  // they really forged while the run went on
  EXPECT_EQ(bare.received, 0);
  EXPECT_EQ(bare.max_matched, 0);
  EXPECT_EQ(foreign.received, 0);
  EXPECT_EQ(foreign.max_matched, 0);
  const auto summary = read_json(dir.str() + "/run/summary.json");
  EXPECT_EQ(summary["samples"].get<std::int64_t>(), 2000);
}

// Process faults under security: the launcher kills and warm-restarts the controller (fault_done and
// the checkpoint go through the launcher's own grant), the restarted controller authenticates
// again; the result still equals simulate bit for bit.
TEST(Security, ProcessFaultsUnderSecurityEqualSimulate) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  TestDomain domain;
  TempDir dir;
  const std::string faults =
      "faults=[{kind: controller_crash, at: 0.05}, {kind: controller_restart, at: 0.1, memory: warm}]";
  std::vector<std::string> argv{doblab_bin(), "run", fig6(), "--out", dir.str() + "/run", "--match-timeout", "20",
                                "--set", "network.domain=" + std::to_string(domain.id()), "--set", "duration=0.2",
                                "--set", faults};
  for (const auto& a : security_set(pki().ours)) argv.push_back(a);
  const Spawned run = spawn_argv(argv, dir.path / "run.log", 120);
  ASSERT_EQ(run.code, 0) << run.out;
  const auto sim = doblab_simulate(fig6(), dir.str() + "/sim", "--set duration=0.2 --set '" + faults + "'");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  expect_same_trajectory(dir.str() + "/run/trajectory.csv", dir.str() + "/sim/trajectory.csv");
  expect_nothing_left(domain);
}

TEST(Security, MonitorPermissionsRefuseACommandWriter) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  TestDomain domain;
  transport::Participant mon(domain, "loopback", "monitor-creds", "", "doblab.00000000000000aa",
                             transport::credentials(secure(pki().ours), "monitor"));
  // Reading is what the monitor may do...
  EXPECT_NO_THROW(transport::StateReader(mon, transport::StateTopic::name, transport::loop_reader_qos(TimingMode::lockstep, 1e-4)));
  // ...writing a command is not: Fast DDS creates no writer, and we say why.
  try {
    transport::CommandWriter w(mon, transport::CommandTopic::name, transport::loop_writer_qos(TimingMode::lockstep, 1e-4));
    ADD_FAILURE() << "a command writer with the monitor's permissions was created";
  } catch (const transport::SecurityError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("permissions " + (pki().ours / "monitor.permissions.p7s").string() +
                     " deny monitor publishing doblab/command"),
              std::string::npos)
        << m;
  }
  // The monitor's certificate with the controller's permissions: no grant for its subject.
  transport::Credentials c = transport::credential_files(pki().ours.string(), "monitor");
  c.permissions = (pki().ours / "controller.permissions.p7s").string();
  try {
    transport::check_credentials(c);
    ADD_FAILURE() << "the controller's permissions were accepted for the monitor's certificate";
  } catch (const transport::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("no grant for 'CN=monitor,O=doblab'"), std::string::npos) << e.what();
  }
}

// Security on one side only: each side's match timeout names it — the secure plant saw a
// participant fail authentication, the unsecured controller saw secure peers of its session —
// and the launchers say the node found no peers (exit 3), not that it died.
TEST(Security, OneSidedSecurityIsNamedOnBothSides) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  const TestDomain domain;
  TempDir dir;
  std::vector<std::string> secure_run{doblab_bin(), "run", fig6(), "--out", dir.str() + "/secure", "--nodes", "plant,monitor",
                                      "--run-id", "5e5e", "--match-timeout", "4", "--set", "duration=0.2",
                                      "--set", "network.domain=" + std::to_string(domain)};
  for (const auto& a : security_set(pki().ours)) secure_run.push_back(a);
  std::vector<std::string> plain_run{doblab_bin(), "run", fig6(), "--out", dir.str() + "/plain", "--nodes", "controller",
                                     "--run-id", "5e5e", "--match-timeout", "4", "--set", "duration=0.2",
                                     "--set", "network.domain=" + std::to_string(domain)};
  Spawned secure_side;
  std::thread t([&] { secure_side = spawn_argv(secure_run, dir.str() + "/secure.log", 40); });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Spawned plain_side = spawn_argv(plain_run, dir.str() + "/plain.log", 40);
  t.join();
  EXPECT_EQ(secure_side.code, 3) << secure_side.out;
  EXPECT_EQ(plain_side.code, 3) << plain_side.out;
  EXPECT_NE(secure_side.out.find("secure)"), std::string::npos) << secure_side.out;
  EXPECT_NE(secure_side.out.find("failed DDS Security authentication ('doblab-controller')"), std::string::npos) << secure_side.out;
  EXPECT_NE(plain_side.out.find("(unsecured)"), std::string::npos) << plain_side.out;
  EXPECT_NE(plain_side.out.find("'doblab-plant' (plant): this session; it is secure and we are not"), std::string::npos)
      << plain_side.out;
  EXPECT_NE(plain_side.out.find("doblab-controller did not find its peers (exit code 3)"), std::string::npos) << plain_side.out;
}

TEST(Security, BadPkiInputsExitTwoNamingTheFile) {
  ASSERT_TRUE(pki().error.empty()) << pki().error;
  TestDomain domain;
  TempDir tmp;
  auto variant = [&](const std::string& name) {
    const fs::path d = tmp.path / name;
    fs::copy(pki().ours, d, fs::copy_options::recursive);
    return d;
  };
  auto plant = [&](const fs::path& d) {
    std::vector<std::string> argv{bin("doblab-plant"), "--config", fig6(), "--match-timeout", "5", "--set",
                                  "network.domain=" + std::to_string(domain.id())};
    for (const auto& a : security_set(d)) argv.push_back(a);
    return spawn_argv(argv, tmp.path / "plant.log", 30);
  };
  auto expect_exit2 = [](const Spawned& r, const std::string& text) {
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << "expected '" << text << "' in:\n" << r.out;
  };
  {  // a missing key
    const fs::path d = variant("missing");
    fs::remove(d / "plant.key.pem");
    expect_exit2(plant(d), "private key " + (d / "plant.key.pem").string() + ": no such file");
  }
  {  // an expired certificate, signed by our CA
    const fs::path d = variant("expired");
    fs::remove(d / "plant.cert.pem");
    const Spawned m = make_pki(d, {"--nodes", "plant", "--start", "20200101000000Z", "--end", "20210101000000Z"});
    ASSERT_EQ(m.code, 0) << m.out;
    expect_exit2(plant(d), "certificate " + (d / "plant.cert.pem").string() + ": expired on Jan  1 00:00:00 2021 GMT");
  }
  {  // a certificate of another CA
    const fs::path d = variant("wrong-ca");
    fs::copy_file(pki().foreign / "plant.cert.pem", d / "plant.cert.pem", fs::copy_options::overwrite_existing);
    fs::copy_file(pki().foreign / "plant.key.pem", d / "plant.key.pem", fs::copy_options::overwrite_existing);
    expect_exit2(plant(d), "certificate " + (d / "plant.cert.pem").string() + ": not signed by the CA " +
                               (d / "ca.cert.pem").string());
  }
  {  // permissions that deny a topic the plant needs (edited, re-signed by make-pki.sh)
    const fs::path d = variant("deny");
    const fs::path xml = d / "plant.permissions.xml";
    std::string text = read_text(xml.string());
    const std::string line = "            <topic>doblab/telemetry</topic>\n";
    ASSERT_NE(text.find(line), std::string::npos);
    text.erase(text.find(line), line.size());
    std::ofstream(xml) << text;
    const Spawned m = make_pki(d, {"--nodes", "plant"});
    ASSERT_EQ(m.code, 0) << m.out;
    EXPECT_NE(m.out.find("signed " + (d / "plant.permissions.p7s").string()), std::string::npos) << m.out;
    expect_exit2(plant(d), "permissions " + (d / "plant.permissions.p7s").string() +
                               " deny plant publishing doblab/telemetry");
    // Through the launcher: the plant's refusal is the run's exit 2, its message in the log tail.
    std::vector<std::string> argv{doblab_bin(), "run", fig6(), "--out", (tmp.path / "deny-run").string(),
                                  "--match-timeout", "10", "--set", "network.domain=" + std::to_string(domain.id())};
    for (const auto& a : security_set(d)) argv.push_back(a);
    expect_exit2(spawn_argv(argv, tmp.path / "deny-run.log"), "deny plant publishing doblab/telemetry");
  }
  {  // a grant whose domains exclude the run's: Fast DDS only declines to match (the run ended
     // after 8.5 s with its log lines); now the node names the file and exits 2 at once
    const fs::path d = variant("domains");
    const fs::path xml = d / "plant.permissions.xml";
    std::string text = read_text(xml.string());
    const std::string all = "<id_range><min>0</min><max>232</max></id_range>";
    ASSERT_NE(text.find(all), std::string::npos);
    for (auto at = text.find(all); at != std::string::npos; at = text.find(all, at)) text.replace(at, all.size(), "<id>7</id>");
    std::ofstream(xml) << text;
    ASSERT_EQ(make_pki(d, {"--nodes", "plant"}).code, 0);
    expect_exit2(plant(d), "permissions " + (d / "plant.permissions.p7s").string() + ": the grant for 'CN=plant,O=doblab' "
                           "allows nothing on domain " + std::to_string(domain.id()));
  }
  {  // the scenario's own checks: no such pki_dir; enabled without one
    std::vector<std::string> argv{doblab_bin(), "run", fig6(), "--set", "network.security.enabled=true", "--set",
                                  "network.security.pki_dir=" + (tmp.path / "nowhere").string()};
    expect_exit2(spawn_argv(argv, tmp.path / "cfg.log"), "network.security.pki_dir: expected the directory made by");
    argv.resize(5);
    expect_exit2(spawn_argv(argv, tmp.path / "cfg.log"), "network.security.pki_dir: required key is missing");
  }
  {  // doblab run checks the launcher's own credentials before it starts a node
    const fs::path d = variant("no-launcher");
    fs::remove(d / "launcher.cert.pem");
    std::vector<std::string> argv{doblab_bin(), "run", fig6(), "--out", (tmp.path / "r").string(), "--set",
                                  "network.domain=" + std::to_string(domain.id())};
    for (const auto& a : security_set(d)) argv.push_back(a);
    expect_exit2(spawn_argv(argv, tmp.path / "run.log"), "certificate " + (d / "launcher.cert.pem").string() +
                                                             ": no such file");
  }
  expect_nothing_left(domain);
}
