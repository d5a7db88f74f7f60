// The MCAP container (mcap.dev/spec, major version 0), the one writer of doblab's .mcap files:
//   <magic> Header <data section> DataEnd <summary section> <summary offsets> Footer <magic>
// Data section: every Schema and Channel (before any message), then Chunks of at most
// kChunkBytes of Message records, each followed by one Message Index per channel in it
// (log time, offset in the chunk), then the Metadata records. Summary section: the Schemas,
// the Channels, Statistics, a Chunk Index per chunk and a Metadata Index per metadata record,
// one Summary Offset per group. CRC32 (IEEE 802.3, reflected 0xEDB88320) of each chunk's
// records (before compression), of the data section (DataEnd) and of the summary (Footer), by
// zlib's crc32 (the data section's combined from the chunks' own). Chunks are stored as they are
// (compression "", the default) or compressed by libzstd ("zstd", level 3). Integers little-endian; strings and byte fields length-prefixed as the spec
// says. The file appears only complete (core/base/atomic_file.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/base/atomic_file.hpp"

namespace doblab {

std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t n);  // start with 0

class McapWriter {
 public:
  static constexpr std::size_t kChunkBytes = 1 << 20;

  // compression: "" (none) or "zstd"; anything else is std::invalid_argument.
  McapWriter(const std::string& path, const std::string& profile, const std::string& library,
             const std::string& compression = "");
  // Before the first message.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema, const std::string& topic, const std::string& encoding,
                            const std::map<std::string, std::string>& metadata = {});
  void message(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data);
  void metadata(const std::string& name, const std::map<std::string, std::string>& values);
  // Closes the last chunk, writes the summary and the footer and commits the file.
  void finish();

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0, size = 0, compressed = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void emit(const std::string& bytes);  // to the file, counting offset and the data CRC
  void emit(const std::string& bytes, std::uint32_t crc);  // the same, its CRC known
  void close_chunk();

  AtomicFile file_;
  std::string compression_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::string> schemas_, channels_;  // their records, repeated in the summary
  std::vector<std::pair<std::uint64_t, std::string>> metadata_;  // offset, name (the record's length below)
  std::vector<std::uint64_t> metadata_lengths_;
  std::string chunk_;  // the current chunk's records
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // by channel: (time, offset)
  std::vector<ChunkIndex> chunks_;
  std::vector<std::uint64_t> channel_counts_;  // by channel
  std::uint64_t messages_ = 0, first_time_ = 0, last_time_ = 0;
  std::uint32_t sequence_ = 0;
  bool started_messages_ = false, finished_ = false;
};

}  // namespace doblab
