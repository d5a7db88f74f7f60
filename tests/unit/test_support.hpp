// Shared helpers of the unit tests (not a test file itself).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/scenario/config.hpp"
#include "core/scenario/scenario.hpp"

namespace doblab::test {

inline std::string paper(const std::string& name) { return std::string(DOBLAB_SOURCE_DIR) + "/config/paper/" + name; }
inline const std::string kFig5 = paper("fig5.yaml");
inline std::string fixture(const std::string& name) {
  return std::string(DOBLAB_SOURCE_DIR) + "/tests/unit/configs/" + name;
}
inline std::string doblab_bin() { return std::string(DOBLAB_BIN_DIR) + "/doblab"; }

inline Scenario paper_scenario(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return load_scenario(paper(name), overrides);
}

// The Fig. 6 regulation case with friction and load switched off: a pure-inertia plant.
inline std::vector<std::string> frictionless(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"plant.disturbance.friction.coulomb=0", "plant.disturbance.friction.viscous=0",
                             "plant.disturbance.load_steps=[]"};
  o.insert(o.end(), more.begin(), more.end());
  return o;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A fresh temporary directory, removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() /
           ("doblab-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
};

// The message of the E that f throws, "" when it throws none.
template <class E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace doblab::test
