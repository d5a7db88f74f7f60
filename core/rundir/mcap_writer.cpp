#include "core/rundir/mcap_writer.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <stdexcept>

namespace doblab {

namespace {

constexpr char kMcapMagic[] = "\x89MCAP0\r\n";
enum McapOp : std::uint8_t {
  kMcapHeader = 0x01, kMcapFooter = 0x02, kMcapSchema = 0x03, kMcapChannel = 0x04, kMcapMessage = 0x05, kMcapChunk = 0x06,
  kMcapMessageIndex = 0x07, kMcapChunkIndex = 0x08, kMcapStatistics = 0x0B, kMcapMetadata = 0x0C, kMcapMetadataIndex = 0x0D,
  kMcapSummaryOffset = 0x0E, kMcapDataEnd = 0x0F
};

void u8(std::string& o, std::uint8_t v) { o.push_back(static_cast<char>(v)); }
template <class T>
void le(std::string& o, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) o.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
}
void str(std::string& o, const std::string& s) {
  le<std::uint32_t>(o, static_cast<std::uint32_t>(s.size()));
  o += s;
}
void string_map(std::string& o, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    str(body, k);
    str(body, v);
  }
  str(o, body);
}
void offset_map(std::string& o, const std::map<std::uint16_t, std::uint64_t>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    le<std::uint16_t>(body, k);
    le<std::uint64_t>(body, v);
  }
  str(o, body);
}
// <opcode><u64 length><content>
std::string record(std::uint8_t op, const std::string& content) {
  std::string r;
  u8(r, op);
  le<std::uint64_t>(r, content.size());
  return r + content;
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t n) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (n > 0) {  // zlib takes a uInt length
    const uInt step = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = ::crc32(c, p, step);
    p += step;
    n -= step;
  }
  return static_cast<std::uint32_t>(c);
}

McapWriter::McapWriter(const std::string& path, const std::string& profile, const std::string& library,
                       const std::string& compression)
    : file_(path), compression_(compression) {
  if (compression_ != "" && compression_ != "zstd") throw std::invalid_argument("McapWriter: compression '" + compression_ + "'");
  emit(std::string(kMcapMagic, 8));
  std::string h;
  str(h, profile);
  str(h, library);
  emit(record(kMcapHeader, h));
}

void McapWriter::emit(const std::string& bytes) {
  file_.write(bytes);
  data_crc_ = crc32_update(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
}

// Bytes whose CRC is known already: the data section's CRC is combined, not recomputed.
void McapWriter::emit(const std::string& bytes, std::uint32_t crc) {
  file_.write(bytes);
  data_crc_ = static_cast<std::uint32_t>(::crc32_combine(data_crc_, crc, static_cast<z_off_t>(bytes.size())));
  offset_ += bytes.size();
}

namespace {
std::string zstd_compress(const std::string& in) {
  std::string out(ZSTD_compressBound(in.size()), '\0');
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}
}  // namespace

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (started_messages_) throw std::logic_error("McapWriter: a schema after the first message");
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 = no schema
  std::string c;
  le<std::uint16_t>(c, id);
  str(c, name);
  str(c, encoding);
  str(c, data);
  schemas_.push_back(record(kMcapSchema, c));
  emit(schemas_.back());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema, const std::string& topic, const std::string& encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (started_messages_) throw std::logic_error("McapWriter: a channel after the first message");
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::string c;
  le<std::uint16_t>(c, id);
  le<std::uint16_t>(c, schema);
  str(c, topic);
  str(c, encoding);
  string_map(c, metadata);
  channels_.push_back(record(kMcapChannel, c));
  chunk_index_.emplace_back();
  channel_counts_.push_back(0);
  emit(channels_.back());
  return id;
}

void McapWriter::message(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data) {
  started_messages_ = true;
  if (channel >= channels_.size()) throw std::logic_error("McapWriter: a message on an undeclared channel");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  if (chunk_.capacity() < kChunkBytes) chunk_.reserve(kChunkBytes + 4096);
  // the record written in place: opcode, length, channel, sequence, log and publish time, data
  char head[1 + 8 + 2 + 4 + 8 + 8];
  char* p = head;
  const auto put = [&p](std::uint64_t v, std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) *p++ = static_cast<char>((v >> (8 * i)) & 0xFF);
  };
  put(kMcapMessage, 1);
  put(2 + 4 + 8 + 8 + data.size(), 8);
  put(channel, 2);
  put(sequence_++, 4);
  put(log_time_ns, 8);
  put(log_time_ns, 8);  // publish time: the log time
  chunk_.append(head, sizeof head);
  chunk_ += data;
  first_time_ = messages_ == 0 ? log_time_ns : std::min(first_time_, log_time_ns);
  last_time_ = std::max(last_time_, log_time_ns);
  ++messages_;
  ++channel_counts_[channel];
  if (chunk_.size() >= kChunkBytes) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ix;
  ix.start = chunk_start_;
  ix.end = chunk_end_;
  ix.offset = offset_;
  ix.size = chunk_.size();
  const std::uint32_t crc = crc32_update(0, chunk_.data(), chunk_.size());  // of the uncompressed records
  const std::string packed = compression_.empty() ? std::string() : zstd_compress(chunk_);
  const std::string& body = compression_.empty() ? chunk_ : packed;
  ix.compressed = body.size();
  // The Chunk record: its header, then the records (compressed or not) as they are.
  std::string head;
  u8(head, kMcapChunk);
  le<std::uint64_t>(head, 8 + 8 + 8 + 4 + 4 + compression_.size() + 8 + body.size());
  le<std::uint64_t>(head, chunk_start_);
  le<std::uint64_t>(head, chunk_end_);
  le<std::uint64_t>(head, chunk_.size());
  le<std::uint32_t>(head, crc);
  str(head, compression_);
  le<std::uint64_t>(head, body.size());
  emit(head);
  if (compression_.empty()) {
    emit(body, crc);
  } else {
    emit(body);
  }
  ix.length = offset_ - ix.offset;
  const std::uint64_t index_start = offset_;
  for (std::uint16_t channel = 0; channel < chunk_index_.size(); ++channel) {
    const auto& entries = chunk_index_[channel];
    if (entries.empty()) continue;
    std::string m;
    le<std::uint16_t>(m, channel);
    std::string body;
    for (const auto& [t, off] : entries) {
      le<std::uint64_t>(body, t);
      le<std::uint64_t>(body, off);
    }
    str(m, body);
    ix.index_offsets[channel] = offset_;
    emit(record(kMcapMessageIndex, m));
  }
  ix.index_length = offset_ - index_start;
  chunks_.push_back(ix);
  chunk_.clear();
  for (auto& entries : chunk_index_) entries.clear();
}

void McapWriter::metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  close_chunk();  // metadata records live outside chunks
  std::string c;
  str(c, name);
  string_map(c, values);
  const std::string r = record(kMcapMetadata, c);
  metadata_.emplace_back(offset_, name);
  metadata_lengths_.push_back(r.size());
  emit(r);
}

void McapWriter::finish() {
  if (finished_) return;
  close_chunk();
  std::string end;
  le<std::uint32_t>(end, data_crc_);  // CRC of the file up to DataEnd
  emit(record(kMcapDataEnd, end));
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const std::string& r : records) {
      emit(r);
      summary_crc = crc32_update(summary_crc, r.data(), r.size());
    }
    groups.push_back({op, start, offset_ - start});
  };
  group(kMcapSchema, schemas_);
  group(kMcapChannel, channels_);
  std::string st;
  le<std::uint64_t>(st, messages_);
  le<std::uint16_t>(st, static_cast<std::uint16_t>(schemas_.size()));
  le<std::uint32_t>(st, static_cast<std::uint32_t>(channels_.size()));
  le<std::uint32_t>(st, 0u);  // attachments
  le<std::uint32_t>(st, static_cast<std::uint32_t>(metadata_.size()));
  le<std::uint32_t>(st, static_cast<std::uint32_t>(chunks_.size()));
  le<std::uint64_t>(st, first_time_);
  le<std::uint64_t>(st, last_time_);
  std::map<std::uint16_t, std::uint64_t> counts;
  for (std::uint16_t ch = 0; ch < channel_counts_.size(); ++ch) {
    if (channel_counts_[ch] > 0) counts[ch] = channel_counts_[ch];
  }
  offset_map(st, counts);
  group(kMcapStatistics, {record(kMcapStatistics, st)});
  std::vector<std::string> chunk_indexes;
  for (const ChunkIndex& ix : chunks_) {
    std::string c;
    le<std::uint64_t>(c, ix.start);
    le<std::uint64_t>(c, ix.end);
    le<std::uint64_t>(c, ix.offset);
    le<std::uint64_t>(c, ix.length);
    offset_map(c, ix.index_offsets);
    le<std::uint64_t>(c, ix.index_length);
    str(c, compression_);
    le<std::uint64_t>(c, ix.compressed);
    le<std::uint64_t>(c, ix.size);
    chunk_indexes.push_back(record(kMcapChunkIndex, c));
  }
  group(kMcapChunkIndex, chunk_indexes);
  std::vector<std::string> metadata_indexes;
  for (std::size_t i = 0; i < metadata_.size(); ++i) {
    std::string c;
    le<std::uint64_t>(c, metadata_[i].first);
    le<std::uint64_t>(c, metadata_lengths_[i]);
    str(c, metadata_[i].second);
    metadata_indexes.push_back(record(kMcapMetadataIndex, c));
  }
  group(kMcapMetadataIndex, metadata_indexes);
  const std::uint64_t offsets_start = offset_;
  for (const Group& g : groups) {
    std::string c;
    u8(c, g.op);
    le<std::uint64_t>(c, g.start);
    le<std::uint64_t>(c, g.length);
    const std::string r = record(kMcapSummaryOffset, c);
    emit(r);
    summary_crc = crc32_update(summary_crc, r.data(), r.size());
  }
  // Footer: its CRC covers the summary, the offsets and the footer up to summary_offset_start.
  std::string f;
  le<std::uint64_t>(f, summary_start);
  le<std::uint64_t>(f, offsets_start);
  std::string head;
  u8(head, kMcapFooter);
  le<std::uint64_t>(head, f.size() + 4);
  summary_crc = crc32_update(summary_crc, head.data(), head.size());
  summary_crc = crc32_update(summary_crc, f.data(), f.size());
  le<std::uint32_t>(f, summary_crc);
  emit(head + f);
  emit(std::string(kMcapMagic, 8));
  file_.commit();
  finished_ = true;
}

}  // namespace doblab
