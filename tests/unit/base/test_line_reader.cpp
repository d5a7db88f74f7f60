// LineReader: lines, their numbers and byte offsets, a torn last line, a line over the bound
// skipped (also across buffer refills), and a file far larger than its buffer.
#include "core/base/line_reader.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>

#include "tests/unit/test_support.hpp"

namespace doblab {
namespace {

struct Got {
  LineReader::Status status;
  std::string text;
  std::int64_t number;
  std::uint64_t begin, end;
};

std::vector<Got> read_all_lines(const std::string& path, std::size_t max_line) {
  LineReader r(path, max_line);
  EXPECT_TRUE(r.is_open());
  std::vector<Got> out;
  std::string_view line;
  for (LineReader::Status s; (s = r.next(line)) != LineReader::Status::end;) {
    out.push_back({s, std::string(line), r.number(), r.begin_offset(), r.end_offset()});
    if (out.size() > 1000000) break;  // a reader that never ends fails below, not hangs
  }
  return out;
}

using S = LineReader::Status;

TEST(LineReader, GivesLinesWithNumbersAndOffsetsAndATornTail) {
  test::TempDir d;
  const std::string p = d.str() + "/f";
  std::ofstream(p) << "ab\n\ncde\nfg";
  const auto g = read_all_lines(p, 16);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].status, S::line);
  EXPECT_EQ(g[0].text, "ab");
  EXPECT_EQ(g[0].begin, 0u);
  EXPECT_EQ(g[0].end, 3u);
  EXPECT_EQ(g[1].text, "");
  EXPECT_EQ(g[1].begin, 3u);
  EXPECT_EQ(g[2].text, "cde");
  EXPECT_EQ(g[2].number, 3);
  EXPECT_EQ(g[2].end, 8u);
  EXPECT_EQ(g[3].status, S::torn);
  EXPECT_EQ(g[3].text, "fg");
  EXPECT_EQ(g[3].number, 4);
  EXPECT_EQ(g[3].begin, 8u);
  EXPECT_EQ(g[3].end, 10u);
}

TEST(LineReader, SkipsALineOverTheBoundAndGoesOn) {
  test::TempDir d;
  const std::string p = d.str() + "/f";
  // a 200 000-byte line: longer than the 64 KiB buffer, so the skip spans refills
  std::ofstream(p) << "12345\n123456\n" << std::string(200000, 'x') << "\nok\n" << std::string(7, 'y');
  const auto g = read_all_lines(p, 5);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_EQ(g[0].status, S::line);  // exactly the bound
  EXPECT_EQ(g[1].status, S::too_long);
  EXPECT_EQ(g[1].begin, 6u);
  EXPECT_EQ(g[1].end, 13u);
  EXPECT_EQ(g[2].status, S::too_long);
  EXPECT_EQ(g[2].number, 3);
  EXPECT_EQ(g[2].begin, 13u);
  EXPECT_EQ(g[2].end, 13u + 200001u);
  EXPECT_EQ(g[3].status, S::line);
  EXPECT_EQ(g[3].text, "ok");
  EXPECT_EQ(g[4].status, S::too_long);  // a torn tail over the bound
  EXPECT_EQ(g[4].end, 13u + 200001u + 3u + 7u);
  LineReader r(p, 5);
  std::string_view v;
  r.next(v);
  r.next(v);
  EXPECT_EQ(r.too_long_message(), p + ":2: a line longer than 5 bytes");
}

TEST(LineReader, ReadsAFileManyTimesItsBufferLineByLine) {
  test::TempDir d;
  const std::string p = d.str() + "/f";
  {
    std::ofstream out(p);
    for (int i = 0; i < 100000; ++i) out << i << ",row\n";
  }
  LineReader r(p, 64);
  std::string_view line;
  std::int64_t n = 0;
  std::uint64_t end = 0;
  bool in_order = true;
  while (r.next(line) == S::line) {
    in_order = in_order && line == std::to_string(n) + ",row" && r.begin_offset() == end;
    end = r.end_offset();
    ++n;
  }
  EXPECT_TRUE(in_order);
  EXPECT_EQ(n, 100000);
  EXPECT_EQ(end, std::filesystem::file_size(p));
}

TEST(LineReader, AMissingFileIsNotOpenAndEmpty) {
  LineReader r("/nonexistent/doblab-line-reader", 8);
  EXPECT_FALSE(r.is_open());
  std::string_view line;
  EXPECT_EQ(r.next(line), S::end);
}

}  // namespace
TEST(LineReader, AFifoIsNotOpenedAndSaysSo) {
  test::TempDir d;
  const std::string fifo = d.str() + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  LineReader r(fifo, 100);  // returns at once: no writer is waited for
  EXPECT_FALSE(r.is_open());
  EXPECT_TRUE(r.not_regular());
  const LineReader missing(d.str() + "/none", 100);
  EXPECT_FALSE(missing.is_open());
  EXPECT_FALSE(missing.not_regular());  // absent is not "not regular"
}

}  // namespace doblab
