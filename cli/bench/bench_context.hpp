// What every measurement of `doblab bench` shares: the plan (counts and durations), the scenario,
// doblab's executables (checked to exist), the DDS domain pair (doblab runs on N, the bare
// baselines on N+1; N from --domain or from the pid), a temporary directory removed at the end
// (each measurement gets a fresh subdirectory), the PKI of the security case, the error list of
// the result, and the interrupt flag every wait for a child honours.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "launch/process.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::bench {

struct Plan {
  bool quick = false;
  bool tiny = false;
  int repetitions = 3;
  double lockstep_duration = 2.0;  // simulated s at the scenario's T_s
  double realtime_duration_1khz = 20.0;
  double realtime_duration = 10.0;  // 2, 5, 10 kHz
  std::vector<int> rates_hz{1000, 2000, 5000, 10000};
  int simulate_repetitions = 5;
  std::optional<int> domain;  // doblab's domain (baselines on +1); default from the pid
  bool profile = false;       // --profile: each doblab run's nodes say where their threads spent the loop
  // --only: the groups measured (kGroups); empty = all.
  std::set<std::string> only;
  bool runs(const std::string& group) const { return only.empty() || only.count(group) > 0; }
};

// The groups of --only: lockstep (with monitor, dashboard), security, sessions, realtime, inprocess,
// axes (several independent axes against the keyed ping-pong: bench_axes.hpp).
extern const std::vector<std::string> kGroups;

// SIGINT/SIGTERM received by `doblab bench` (its handler sets it): a child being waited for is
// stopped (SIGTERM, SIGKILL 5 s later) and no further measurement starts.
extern std::atomic<int> g_interrupted;

// A directory of our own under the system temp dir, removed with everything in it.
struct TempDir {
  std::filesystem::path path;
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

class Context {
 public:
  // Throws std::runtime_error when an executable is missing; makes the PKI (a failure is an error
  // of the result, and the security case is skipped).
  Context(Plan plan, std::string config);

  const Plan& plan() const { return plan_; }
  const std::string& config() const { return config_; }
  const Scenario& scenario() const { return scenario_; }
  const std::string& doblab() const { return doblab_; }      // the CLI (doblab run, analyze)
  const std::string& pingpong() const { return pingpong_; }  // the bare baseline
  int run_domain() const { return run_domain_; }
  int base_domain() const { return base_domain_; }
  const std::string& pki() const { return pki_; }  // "" = none: the security case is skipped
  const std::filesystem::path& temp_dir() const { return tmp_.path; }

  // Samples of a lockstep measurement: lockstep_duration / T_s.
  std::int64_t lockstep_samples() const;
  // Run time of a realtime measurement at `hz`.
  double realtime_duration(int hz) const;

  // A new, empty directory under the temp dir named after `tag` (names are never reused).
  std::string fresh_dir(const std::string& tag);
  // Printed at once and kept for the result's "errors" (exit 1).
  void error(const std::string& what);
  const std::vector<std::string>& errors() const { return errors_; }
  static void progress(const std::string& what);

  // wait_child(pid, timeout_s) with a 5 s SIGTERM grace, ended early by g_interrupted.
  static cli::ChildExit wait(pid_t pid, double timeout_s);

 private:
  void make_pki();

  Plan plan_;
  std::string config_;
  Scenario scenario_;
  std::string doblab_, pingpong_;
  std::string pki_;
  int run_domain_ = 0, base_domain_ = 0;
  TempDir tmp_;
  int counter_ = 0;
  std::vector<std::string> errors_;
};

}  // namespace doblab::bench
