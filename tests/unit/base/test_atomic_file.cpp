// Outputs that never lie: a file appears complete or not at all, every write is
// checked, and a full disk is an error naming the path and the system's error text.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>

#include "core/base/atomic_file.hpp"
#include "core/rundir/run_output.hpp"
#include "tests/unit/test_support.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> n;
  for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

std::string thrown(const std::function<void()>& f) { return doblab::test::error_of<OutputError>(f); }

// A 64 KiB tmpfs mounted on a fresh directory, unmounted at scope exit; `ok` is false where
// mounting is not permitted (not root, no CAP_SYS_ADMIN).
struct SmallTmpfs {
  test::TempDir dir;
  bool ok = false;
  SmallTmpfs() { ok = ::mount("tmpfs", dir.str().c_str(), "tmpfs", 0, "size=64k") == 0; }
  ~SmallTmpfs() {
    if (ok) ::umount2(dir.str().c_str(), MNT_DETACH);
  }
};

std::vector<TrajectoryRow> rows(int n) {
  std::vector<TrajectoryRow> r(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    r[static_cast<std::size_t>(k)].k = k;
    r[static_cast<std::size_t>(k)].t = k * 1e-4;
    r[static_cast<std::size_t>(k)].q = 1.0 / (k + 3.0);
  }
  return r;
}

}  // namespace

TEST(AtomicFile, CommitPublishesTheWholeFileAndNothingElse) {
  test::TempDir dir;
  const std::string p = dir.str() + "/out.txt";
  {
    AtomicFile f(p);
    f.write("hello ");
    f.write(std::string(200000, 'x'));  // larger than the buffer: written through
    f.write("\nend\n");
    EXPECT_FALSE(fs::exists(p));  // not visible before commit
    f.commit();
  }
  EXPECT_EQ(test::read_text(p), "hello " + std::string(200000, 'x') + "\nend\n");
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"out.txt"});
  EXPECT_EQ(fs::status(p).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
}

TEST(AtomicFile, WithoutCommitNothingAppearsAndAnOlderFileStays) {
  test::TempDir dir;
  const std::string p = dir.str() + "/summary.json";
  std::ofstream(p) << "old";
  {
    AtomicFile f(p);
    f.write("new but abandoned");
  }
  EXPECT_EQ(test::read_text(p), "old");
  EXPECT_EQ(names_in(dir.path), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, MissingDirectoryNamesThePath) {
  EXPECT_EQ(thrown([] { AtomicFile f("/nonexistent-dir/x.csv"); }),
            "/nonexistent-dir/x.csv: cannot create: No such file or directory");
}

TEST(AtomicFile, DevFullReportsNoSpace) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(thrown([&] { write_all(fd, "abc", 3, "/dev/full"); }), "/dev/full: write failed: No space left on device");
  ::close(fd);
}

TEST(AtomicFile, FullTmpfsFailsLoudlyAndLeavesNoPartialFile) {
  SmallTmpfs t;
  if (!t.ok) GTEST_SKIP() << "mounting a tmpfs is not permitted here (the /dev/full test covers write(2))";
  const std::string csv = t.dir.str() + "/trajectory.csv", json = t.dir.str() + "/summary.json";
  std::ofstream(json) << "{\"old\": true}\n";
  // 10 000 rows ≈ 600 KiB > 64 KiB
  EXPECT_EQ(thrown([&] { write_trajectory_csv(csv, rows(10000)); }),
            csv + ": write failed: No space left on device");
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_EQ(names_in(t.dir.path), std::vector<std::string>{"summary.json"});  // no temporary left
  // the disk is free again after the failure: a small file fits and replaces the old one whole
  write_json(json, nlohmann::json{{"rms_error", 0.25}});
  EXPECT_EQ(nlohmann::json::parse(test::read_text(json)).at("rms_error").get<double>(), 0.25);
  // a JSON larger than the disk: the old content stays
  nlohmann::json big;
  big["x"] = std::string(100000, 'y');
  EXPECT_EQ(thrown([&] { write_json(json, big); }), json + ": write failed: No space left on device");
  EXPECT_EQ(nlohmann::json::parse(test::read_text(json)).at("rms_error").get<double>(), 0.25);
}

// The real CLI on a full disk: exit 1 with the path and errno text, never "wrote".
TEST(AtomicFile, SimulateOnAFullDiskExitsOneAndNeverSaysWrote) {
  SmallTmpfs t;
  if (!t.ok) GTEST_SKIP() << "mounting a tmpfs is not permitted here";
  const auto r = test::run_command(test::doblab_bin() + " simulate " + test::paper("fig5.yaml") + " --out " +
                                   t.dir.str() + "/run");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "doblab simulate: error: " + t.dir.str() +
                          "/run/trajectory.csv: write failed: No space left on device\n");
  // No output, temporary or partial; only the directory's writer lock (docs/record.md).
  EXPECT_EQ(names_in(t.dir.path / "run"), std::vector<std::string>{".doblab-run.lock"});
}

TEST(RunOutput, StreamingWriterEqualsTheWholeFileWriter) {
  test::TempDir dir;
  const auto r = rows(1234);
  write_trajectory_csv(dir.str() + "/a.csv", r);
  TrajectoryCsvWriter w(dir.str() + "/b.csv");
  for (const auto& row : r) w.append(row);
  EXPECT_EQ(w.rows(), 1234);
  w.commit();
  EXPECT_EQ(test::read_text(dir.str() + "/a.csv"), test::read_text(dir.str() + "/b.csv"));
  const auto back = read_trajectory_csv(dir.str() + "/b.csv");
  ASSERT_EQ(back.size(), 1234u);
  EXPECT_EQ(back[1000].q, 1.0 / 1003.0);
}

TEST(RunOutput, JsonWithInvalidUtf8IsWrittenNotThrown) {
  test::TempDir dir;
  write_json(dir.str() + "/s.json", nlohmann::json{{"name", std::string("bad\xFF")}});
  EXPECT_EQ(nlohmann::json::parse(test::read_text(dir.str() + "/s.json")).at("name").get<std::string>(),
            "bad\xEF\xBF\xBD");
}
