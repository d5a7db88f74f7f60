// analyze --export with hostile paths and failing writes; design/analyze ranges that used to hang.
// Runs the real binary with an argv (posix_spawn, no shell) so that the test itself cannot be
// the one interpreting the path.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/unit/test_support.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code = -1;
  std::string out;
};

// argv without a shell; output (stdout + stderr) captured in a file; killed after 60 s.
CliRun run_argv(const std::vector<std::string>& args, const fs::path& cwd) {
  const fs::path log = cwd / "doblab-output.txt";
  std::vector<std::string> words{std::string(DOBLAB_BIN_DIR) + "/doblab"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  CliRun r;
  pid_t pid = -1;
  const fs::path old = fs::current_path();
  fs::current_path(cwd);  // relative hostile paths land in the test's own directory
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  fs::current_path(old);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return r;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.out = "TIMED OUT";
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.out = ss.str();
  return r;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("doblab-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using doblab::test::kFig5;

}  // namespace

TEST(AnalysisExportSafety, HostilePathsAreDataNotShell) {
  const fs::path dir = fresh_dir("hostile");
  // Quotes, `;`, `$()`, backticks, a newline and spaces in one path; and a leading dash.
  const std::vector<std::string> hostile = {
      "x'; touch INJECTED_A; echo '$(touch INJECTED_B) `touch INJECTED_C` a b; touch INJECTED_D\n"
      "touch INJECTED_E \"; touch INJECTED_F; \"",
      "-dash start",
  };
  for (const auto& h : hostile) {
    const CliRun r = run_argv({"analyze", kFig5, "--export", h}, dir);
    EXPECT_EQ(r.code, 0) << h << "\n" << r.out;
    // The directory exists under its literal name and holds the data.
    EXPECT_TRUE(fs::exists(dir / h / "inner_response.csv")) << h;
    EXPECT_GT(fs::file_size(dir / h / "root_locus_alpha.csv"), 1000u) << h;
  }
  for (const char* f : {"INJECTED_A", "INJECTED_B", "INJECTED_C", "INJECTED_D", "INJECTED_E", "INJECTED_F"}) {
    EXPECT_FALSE(fs::exists(dir / f)) << f;
    EXPECT_FALSE(fs::exists(fs::path(DOBLAB_SOURCE_DIR) / f)) << f;
  }
  fs::remove_all(dir);
}

TEST(AnalysisExportSafety, FailedWritesExitOneNamingThePathNeverWrote) {
  const fs::path dir = fresh_dir("failwrite");
  // A directory where the CSV should go: the rename over it fails (EISDIR).
  fs::create_directories(dir / "out" / "root_locus_alpha.csv");
  CliRun r = run_argv({"analyze", kFig5, "--export", (dir / "out").string()}, dir);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot write " + (dir / "out" / "root_locus_alpha.csv").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Is a directory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  // An export "directory" below a regular file.
  std::ofstream(dir / "plain") << "x";
  r = run_argv({"analyze", kFig5, "--export", (dir / "plain" / "sub").string()}, dir);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot create " + (dir / "plain" / "sub").string()), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(AnalysisExportSafety, RangesThatUsedToHangAreRejectedOrFast) {
  const fs::path dir = fresh_dir("ranges");
  CliRun r = run_argv({"design", "--sample-time", "1e-3", "--inertia-range", "0.002", "0.004", "--delay", "500.5"}, dir);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--delay must be in [0, 50] samples"), std::string::npos) << r.out;
  r = run_argv({"design", "--sample-time", "1e-3", "--inertia-range", "0.002", "0.004", "--max-bandwidth", "1e308"}, dir);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--max-bandwidth must be <= 100/T_s"), std::string::npos) << r.out;
  r = run_argv({"analyze", kFig5, "--set", "controller.dob.bandwidth=1e308"}, dir);
  EXPECT_EQ(r.code, 2) << r.out;
  // (the config loader bounds the bandwidth first now; the analysis' own range check is the
  // second line of defence)
  EXPECT_NE(r.out.find("controller.dob.bandwidth"), std::string::npos) << r.out;
  r = run_argv({"analyze", kFig5, "--set", "network.command_delay.samples=100", "--json"}, dir);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"max_pole_modulus\""), std::string::npos);
  fs::remove_all(dir);
}
