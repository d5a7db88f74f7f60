#include "core/base/install_layout.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "tests/unit/test_support.hpp"

using namespace doblab;
namespace fs = std::filesystem;

namespace {
void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "";
}
}  // namespace

TEST(InstallLayout, InstalledPrefixHoldsTheDataUnderShareDoblab) {
  test::TempDir t;
  const fs::path prefix = t.path / "opt" / "doblab";
  touch(prefix / "bin" / "doblab");
  fs::create_directories(prefix / "share" / "doblab" / "config" / "dds");
  EXPECT_EQ(data_dir_for(prefix / "bin" / "doblab"), prefix / "share" / "doblab");
}

TEST(InstallLayout, InstalledLayoutWinsOverABuildTreeMarker) {
  test::TempDir t;
  fs::create_directories(t.path / "share" / "doblab" / "config");
  fs::create_directories(t.path / "src" / "config");
  fs::create_directories(t.path / "bin");
  std::ofstream(t.path / "bin" / kBuildTreeMarker) << (t.path / "src").string() << "\n";
  EXPECT_EQ(data_dir_for(t.path / "bin" / "doblab-plant"), t.path / "share" / "doblab");
  fs::remove_all(t.path / "share");
  EXPECT_EQ(data_dir_for(t.path / "bin" / "doblab-plant"), t.path / "src");  // the marker was readable
}

TEST(InstallLayout, BuildTreeMarkerNamesTheSourceTree) {
  test::TempDir t;
  fs::create_directories(t.path / "src" / "config");
  fs::create_directories(t.path / "build");
  std::ofstream(t.path / "build" / kBuildTreeMarker) << (t.path / "src").string() << "\n";
  EXPECT_EQ(data_dir_for(t.path / "build" / "doblab"), t.path / "src");
}

TEST(InstallLayout, MarkerNamingNoSourceTreeIsAnErrorThatNamesTheMarker) {
  test::TempDir t;
  fs::create_directories(t.path / "build");
  const fs::path marker = t.path / "build" / kBuildTreeMarker;
  std::ofstream(marker) << (t.path / "gone").string() << "\n";
  try {
    data_dir_for(t.path / "build" / "doblab");
    FAIL() << "expected InstallLayoutError";
  } catch (const InstallLayoutError& e) {
    EXPECT_NE(std::string(e.what()).find(marker.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gone"), std::string::npos) << e.what();
  }
}

TEST(InstallLayout, NeitherLayoutIsAnErrorThatNamesBothPlaces) {
  test::TempDir t;
  touch(t.path / "bin" / "doblab");
  try {
    data_dir_for(t.path / "bin" / "doblab");
    FAIL() << "expected InstallLayoutError";
  } catch (const InstallLayoutError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((t.path / "share" / "doblab" / "config").string()), std::string::npos) << what;
    EXPECT_NE(what.find((t.path / "bin" / kBuildTreeMarker).string()), std::string::npos) << what;
  }
}

// This test binary runs from the build tree: its data is this source tree, its siblings the nodes.
TEST(InstallLayout, TheRunningTestBinaryFindsThisSourceTreeAndItsSiblings) {
  EXPECT_EQ(fs::canonical(data_dir()), fs::canonical(DOBLAB_SOURCE_DIR));
  EXPECT_EQ(fs::canonical(bin_dir()), fs::canonical(DOBLAB_BIN_DIR));
  EXPECT_TRUE(fs::exists(data_file("config/dds/loopback.xml")));
  EXPECT_TRUE(fs::exists(bin_dir() / "doblab"));
}
