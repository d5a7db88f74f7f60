// `cmake --install` into a temporary prefix (docs/design.md §10): the installed binaries find their data
// under <prefix>/share/doblab and each other in <prefix>/bin, never through the source or build
// tree. The strongest check runs the installed `doblab run` with both trees out of reach (an empty
// tmpfs mounted over them in a private mount namespace) from a cwd outside them, and requires the
// lockstep result to equal `doblab simulate` bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

#include "tests/unit/test_support.hpp"

using namespace doblab::test;
namespace fs = std::filesystem;

namespace {

const char* kPrograms[] = {"doblab", "doblab-plant", "doblab-controller", "doblab-monitor", "doblab-pingpong"};

// This helper's DDS domains are 160..169.
int domain() { return 160 + static_cast<int>(::getpid() % 10); }

std::string quoted(const std::string& s) { return "'" + s + "'"; }

bool inside(const fs::path& p, const fs::path& dir) {
  const std::string a = fs::weakly_canonical(p).string(), b = fs::weakly_canonical(dir).string();
  return a == b || a.rfind(b + "/", 0) == 0;
}

}  // namespace

// One installation shared by the tests of this file (not in the anonymous namespace: a unity
// build would warn of TEST_F bases of internal linkage, -Wsubobject-linkage).
class Install : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<TempDir>();
    prefix_ = tmp_->path / "prefix";
    install_ = run_command("timeout 120 cmake --install " + quoted(DOBLAB_BIN_DIR) + " --prefix " + quoted(prefix_.string()));
  }
  static void TearDownTestSuite() { tmp_.reset(); }
  void SetUp() override { ASSERT_EQ(install_.exit_code, 0) << install_.output; }

  static fs::path data() { return prefix_ / "share" / "doblab"; }
  static std::string installed(const std::string& program) { return (prefix_ / "bin" / program).string(); }

  static inline std::unique_ptr<TempDir> tmp_;
  static inline fs::path prefix_;
  static inline CommandResult install_;
};


TEST_F(Install, PrefixHoldsTheProgramsTheScenariosTheProfilesTheIdlAndThePlotScript) {
  for (const char* p : kPrograms) {
    EXPECT_TRUE(fs::exists(installed(p))) << p;
    EXPECT_NE(fs::status(installed(p)).permissions() & fs::perms::owner_exec, fs::perms::none) << p;
  }
  for (const char* f : {"config/dds/loopback.xml", "config/paper/fig5.yaml", "config/paper/fig6_regulation.yaml",
                        "idl/doblab.idl", "scripts/plot_analysis.py"}) {
    EXPECT_TRUE(fs::exists(data() / f)) << f;
  }
  // The PKI maker on PATH (docs/security.md), the same script as scripts/make-pki.sh.
  EXPECT_NE(fs::status(installed("doblab-make-pki")).permissions() & fs::perms::owner_exec, fs::perms::none);
  EXPECT_EQ(read_text(installed("doblab-make-pki")), read_text(std::string(DOBLAB_SOURCE_DIR) + "/scripts/make-pki.sh"));
  // Everything under config/ in the source tree is installed, file for file.
  const fs::path src_config = fs::path(DOBLAB_SOURCE_DIR) / "config";
  for (const auto& e : fs::recursive_directory_iterator(src_config)) {
    if (e.is_regular_file()) {
      EXPECT_TRUE(fs::exists(data() / "config" / fs::relative(e.path(), src_config))) << e.path();
    }
  }
}

// Not a path into the source or build tree is compiled into an installed program.
TEST_F(Install, InstalledProgramsNameNeitherTheSourceNorTheBuildTree) {
  for (const char* p : kPrograms) {
    std::ifstream in(installed(p), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 10000u) << p;
    EXPECT_EQ(bytes.find(DOBLAB_SOURCE_DIR), std::string::npos) << p << " names " << DOBLAB_SOURCE_DIR;
    EXPECT_EQ(bytes.find(DOBLAB_BIN_DIR), std::string::npos) << p << " names " << DOBLAB_BIN_DIR;
  }
}

TEST_F(Install, InstalledRunEqualsSimulateWithTheSourceAndBuildTreesOutOfReach) {
  if (::geteuid() != 0 || run_command("command -v unshare").exit_code != 0) GTEST_SKIP() << "needs root and unshare";
  ASSERT_FALSE(inside(prefix_, DOBLAB_SOURCE_DIR)) << "the temporary prefix must lie outside the source tree";
  ASSERT_FALSE(inside(prefix_, DOBLAB_BIN_DIR));
  const std::string config = (data() / "config/paper/fig6_regulation.yaml").string();
  const std::string out = (tmp_->path / "out").string();
  std::string hide = "mount -t tmpfs doblab-hidden " + quoted(DOBLAB_SOURCE_DIR);
  if (!inside(DOBLAB_BIN_DIR, DOBLAB_SOURCE_DIR)) hide += " && mount -t tmpfs doblab-hidden " + quoted(DOBLAB_BIN_DIR);
  const std::string script =
      hide + " && test ! -e " + quoted(std::string(DOBLAB_SOURCE_DIR) + "/CMakeLists.txt") + " && test ! -e " +
      quoted(std::string(DOBLAB_BIN_DIR) + "/doblab") + " && cd / && " + quoted(installed("doblab")) + " run " +
      quoted(config) + " --set duration=0.05 --set network.domain=" + std::to_string(domain()) + " --out " +
      quoted(out + "/run") + " && " + quoted(installed("doblab")) + " simulate " + quoted(config) +
      " --set duration=0.05 --out " + quoted(out + "/sim");
  const auto r = run_command("timeout -k 10 120 unshare --mount --propagation private sh -c " + quoted(script));
  if (r.exit_code != 0 && r.output.find("unshare failed") != std::string::npos) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("nodes finished: monitor=exit code 0"), std::string::npos) << r.output;
  const std::string a = read_text(out + "/sim/trajectory.csv"), b = read_text(out + "/run/trajectory.csv");
  ASSERT_GT(std::count(a.begin(), a.end(), '\n'), 500) << "500 samples and a header";
  EXPECT_TRUE(a == b) << "the installed lockstep run differs from simulate";
}

// The prefix is relocatable: moved as a whole, it still finds its data (from a cwd outside it).
TEST_F(Install, AMovedPrefixStillFindsItsData) {
  const fs::path moved = tmp_->path / "elsewhere" / "doblab";
  fs::create_directories(moved.parent_path());
  fs::copy(prefix_, moved, fs::copy_options::recursive);
  const std::string out = (tmp_->path / "moved-sim").string();
  const auto r = run_command("cd / && " + quoted((moved / "bin/doblab").string()) + " simulate " +
                             quoted((moved / "share/doblab/config/paper/fig5.yaml").string()) +
                             " --set duration=0.01 --out " + quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // demo locates its scenario through the data directory: with none it names where it looked.
  const fs::path lone = tmp_->path / "lone" / "doblab";
  fs::create_directories(lone.parent_path());
  fs::copy_file(installed("doblab"), lone);
  const auto d = run_command("cd / && " + quoted(lone.string()) + " demo");
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find((tmp_->path / "share/doblab/config").string()), std::string::npos) << d.output;
  EXPECT_NE(d.output.find((lone.parent_path() / "doblab-data-dir").string()), std::string::npos) << d.output;
}
