#include "cli/bench/bench_context.hpp"

#include <unistd.h>

#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>

#include "core/scenario/config.hpp"
#include "core/base/install_layout.hpp"

namespace doblab::bench {

namespace fs = std::filesystem;

std::atomic<int> g_interrupted{0};

const std::vector<std::string> kGroups{"lockstep", "security", "sessions", "realtime", "inprocess", "axes"};

TempDir::TempDir() {
  std::random_device rd;
  path = fs::temp_directory_path() / ("doblab-bench-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(path);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

Context::Context(Plan plan, std::string config) : plan_(std::move(plan)), config_(std::move(config)) {
  doblab_ = cli::sibling_executable("doblab");  // the nodes and the ping-pong are siblings
  pingpong_ = cli::sibling_executable("doblab-pingpong");
  for (const auto& exe : {doblab_, pingpong_, cli::sibling_executable("doblab-plant"),
                          cli::sibling_executable("doblab-controller"), cli::sibling_executable("doblab-monitor")}) {
    if (!fs::exists(exe)) throw std::runtime_error("doblab bench: " + exe + " not found (build it first)");
  }
  // A domain pair of our own, from the pid: doblab runs on run_domain_, the baseline on +1.
  run_domain_ = plan_.domain.value_or(20 + static_cast<int>(::getpid() % 100) * 2);
  base_domain_ = run_domain_ + 1;
  scenario_ = load_scenario(config_);
  make_pki();
}

std::int64_t Context::lockstep_samples() const {
  return static_cast<std::int64_t>(std::llround(plan_.lockstep_duration / scenario_.sample_time));
}

double Context::realtime_duration(int hz) const {
  return hz == 1000 ? plan_.realtime_duration_1khz : plan_.realtime_duration;
}

std::string Context::fresh_dir(const std::string& tag) {
  const fs::path d = tmp_.path / (tag + "-" + std::to_string(++counter_));
  fs::create_directories(d);
  return d.string();
}

void Context::error(const std::string& what) {
  std::cerr << "doblab bench: " << what << "\n";
  errors_.push_back(what);
}

void Context::progress(const std::string& what) { std::cerr << "doblab bench: " << what << "\n"; }

cli::ChildExit Context::wait(pid_t pid, double timeout_s) { return cli::wait_child(pid, timeout_s, 5.0, &g_interrupted); }

// A PKI of our own (scripts/make-pki.sh, argv); without one the security case is skipped.
void Context::make_pki() {
  const std::string script = doblab::data_file("scripts/make-pki.sh");
  const std::string dir = (tmp_.path / "pki").string();
  const std::string log = (tmp_.path / "make-pki.log").string();
  const pid_t p = cli::spawn_process("/bin/bash", {script, dir, "--nodes", "plant,controller,monitor,launcher"}, log, log);
  const cli::ChildExit f = wait(p, 60);
  if (f.ok()) {
    pki_ = dir;
  } else {
    error("security: scripts/make-pki.sh " + f.describe() + ": " + cli::tail_of_file(log, 600));
  }
}

}  // namespace doblab::bench
