// The MCAP container writer (core/rundir/mcap_writer.hpp): CRC32 against its check value, and a
// written file's frame: magic at both ends, the Footer's offsets pointing at the summary's first
// Schema and at the Summary Offset group, the DataEnd record just before the summary. The full
// read-back by the reference reader is tests/mcap/check.mjs.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/rundir/mcap_writer.hpp"
#include "tests/unit/test_support.hpp"

using namespace doblab;

namespace {
std::uint64_t u64_at(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  return v;
}
}  // namespace

TEST(McapWriter, Crc32CheckValue) {
  EXPECT_EQ(crc32_update(0, "123456789", 9), 0xCBF43926u);  // CRC-32/ISO-HDLC
  // incremental = whole
  EXPECT_EQ(crc32_update(crc32_update(0, "1234", 4), "56789", 5), 0xCBF43926u);
}

TEST(McapWriter, TheFrameOfAWrittenFile) {
  test::TempDir dir;
  const std::string path = dir.str() + "/x.mcap";
  {
    McapWriter w(path, "", "test");
    const auto s = w.add_schema("S", "jsonschema", "{}");
    const auto c = w.add_channel(s, "/a", "json");
    for (int k = 0; k < 100; ++k) w.message(c, static_cast<std::uint64_t>(k) * 1000, "{\"k\":" + std::to_string(k) + "}");
    w.metadata("m", {{"a", "b"}});
    w.finish();
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string b = ss.str();
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GT(b.size(), 64u);
  EXPECT_EQ(b.substr(0, 8), magic);
  EXPECT_EQ(b.substr(b.size() - 8), magic);
  // Footer: opcode 0x02, length 20, summary_start, summary_offset_start, crc
  const std::size_t footer = b.size() - 8 - (1 + 8 + 20);
  EXPECT_EQ(static_cast<unsigned char>(b[footer]), 0x02);
  EXPECT_EQ(u64_at(b, footer + 1), 20u);
  const std::uint64_t summary = u64_at(b, footer + 9), offsets = u64_at(b, footer + 17);
  EXPECT_EQ(static_cast<unsigned char>(b[summary]), 0x03);   // the summary's first Schema
  EXPECT_EQ(static_cast<unsigned char>(b[offsets]), 0x0E);   // a Summary Offset
  EXPECT_EQ(static_cast<unsigned char>(b[summary - 13]), 0x0F);  // DataEnd (1 + 8 + 4 bytes) before it
  std::uint32_t data_crc = 0;
  std::memcpy(&data_crc, b.data() + summary - 4, 4);
  EXPECT_EQ(data_crc, crc32_update(0, b.data(), summary - 13));
}
