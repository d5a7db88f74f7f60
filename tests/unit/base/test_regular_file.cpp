// Input files must be regular files; nothing blocks, nothing throws.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "core/base/regular_file.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

TEST(RegularFile, ReadsAWholeFileUpToTheLimit) {
  test::TempDir dir;
  const std::string p = dir.str() + "/a.txt";
  std::ofstream(p) << "hello\nworld\n";
  const FileText f = read_regular_file(p, 100);
  EXPECT_FALSE(f.error.has_value());
  EXPECT_EQ(f.text, "hello\nworld\n");
  const FileText small = read_regular_file(p, 5);
  ASSERT_TRUE(small.error.has_value());
  EXPECT_EQ(*small.error, "file too large (12 bytes, at most 5)");
  EXPECT_TRUE(small.text.empty());
}

TEST(RegularFile, EveryOtherKindIsAProblemNotABlockOrAThrow) {
  test::TempDir dir;
  const std::string fifo = dir.str() + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(regular_file_problem(fifo), "is a FIFO (named pipe), expected a regular file");
  EXPECT_EQ(read_regular_file(fifo, 100).error, "is a FIFO (named pipe), expected a regular file");
  EXPECT_EQ(regular_file_problem(dir.str()), "is a directory, expected a regular file");
  EXPECT_EQ(regular_file_problem("/dev/null"), "is a device, expected a regular file");
  EXPECT_EQ(regular_file_problem(dir.str() + "/missing"), "file not found");
  EXPECT_EQ(regular_file_problem(""), "empty path");
  const std::string a = dir.str() + "/a", b = dir.str() + "/b";
  ASSERT_EQ(::symlink(a.c_str(), b.c_str()), 0);
  ASSERT_EQ(::symlink(b.c_str(), a.c_str()), 0);
  EXPECT_EQ(regular_file_problem(a), "too many levels of symbolic links (a symlink loop?)");
  EXPECT_EQ(regular_file_problem("/tmp/" + std::string(5000, 'x')), "path too long");
  const std::string f = dir.str() + "/f";
  std::ofstream(f) << "x";
  EXPECT_EQ(regular_file_problem(f + "/below"), "a component of the path is not a directory");
  // a symlink to a regular file is fine
  const std::string link = dir.str() + "/link";
  ASSERT_EQ(::symlink(f.c_str(), link.c_str()), 0);
  EXPECT_FALSE(regular_file_problem(link).has_value());
  EXPECT_EQ(read_regular_file(link, 10).text, "x");
}
