#include "engine/record/mcap_writer.h"

#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <exception>

namespace capstan::engine::mcap {
namespace {

// Little-endian record building.
void u8(std::string& b, std::uint8_t v) { b.push_back(static_cast<char>(v)); }
void u16(std::string& b, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void u32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void u64(std::string& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void str(std::string& b, const std::string& s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}
void strMap(std::string& b, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    str(body, k);
    str(body, v);
  }
  u32(b, static_cast<std::uint32_t>(body.size()));
  b += body;
}
std::string record(Op op, const std::string& content) {
  std::string r;
  r.reserve(content.size() + 9);
  u8(r, static_cast<std::uint8_t>(op));
  u64(r, content.size());
  r += content;
  return r;
}
std::string schemaRecord(const Schema& s) {
  std::string c;
  u16(c, s.id);
  str(c, s.name);
  str(c, s.encoding);
  str(c, s.data);
  return record(Op::kSchema, c);
}
std::string channelRecord(const Channel& ch) {
  std::string c;
  u16(c, ch.id);
  u16(c, ch.schema_id);
  str(c, ch.topic);
  str(c, ch.message_encoding);
  strMap(c, ch.metadata);
  return record(Op::kChannel, c);
}

}  // namespace

bool Writer::open(const std::string& path, const Options& options, std::string& error) {
  close();
  options_ = options;
  offset_ = 0;
  failed_ = false;
  schemas_.clear();
  channels_.clear();
  sequence_.clear();
  channel_counts_.clear();
  streams_.assign(1, OpenChunk{});
  stream_of_.clear();
  chunk_indexes_.clear();
  metadata_index_.clear();
  messages_ = start_ns_ = end_ns_ = 0;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error = "cannot write " + path;
    return false;
  }
  put(std::string(reinterpret_cast<const char*>(kMagic), 8));
  std::string h;
  str(h, options_.profile);
  str(h, options_.library);
  put(record(Op::kHeader, h));
  if (options_.background) {
    stop_ = false;
    worker_ = std::thread([this] { run(); });
  }
  return !failed_;
}

void Writer::enqueue(Job job) {
  if (!worker_.joinable()) {
    process(job);
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(std::move(job));
  }
  cv_.notify_one();
}

void Writer::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopped, and every job done
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    try {
      process(job);
    } catch (const std::exception&) {  // out of memory: the file stops here, and says so
      failed_ = true;
    }
    lock.lock();
  }
}

void Writer::process(Job& job) {
  switch (job.kind) {
    case Job::kBytes: put(job.bytes); break;
    case Job::kMetadata:
      metadata_index_.push_back({offset_, {job.bytes.size(), job.name}});
      put(job.bytes);
      break;
    case Job::kChunk: writeChunk(job.chunk); break;
  }
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  if (file_) enqueue({Job::kBytes, schemaRecord(s), "", {}});
  return s.id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata, bool own_chunks) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, metadata};
  channels_.push_back(c);
  if (own_chunks) {
    stream_of_[c.id] = streams_.size();
    streams_.emplace_back();
  }
  if (file_) enqueue({Job::kBytes, channelRecord(c), "", {}});
  return c.id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t t_ns, const std::string& data) {
  if (!file_) return;
  const auto own = stream_of_.find(channel_id);
  OpenChunk& k = streams_[own == stream_of_.end() ? 0 : own->second];
  if (k.records.empty()) k.start_ns = k.end_ns = t_ns;
  k.start_ns = std::min(k.start_ns, t_ns);
  k.end_ns = std::max(k.end_ns, t_ns);
  if (messages_ == 0) start_ns_ = end_ns_ = t_ns;
  start_ns_ = std::min(start_ns_, t_ns);
  end_ns_ = std::max(end_ns_, t_ns);
  k.index[channel_id].emplace_back(t_ns, k.records.size());
  std::string c;
  c.reserve(22 + data.size());
  u16(c, channel_id);
  u32(c, sequence_[channel_id]++);
  u64(c, t_ns);
  u64(c, t_ns);
  c += data;
  k.records += record(Op::kMessage, c);
  ++messages_;
  ++channel_counts_[channel_id];
  const bool old = options_.chunk_seconds > 0 && static_cast<double>(k.end_ns - k.start_ns) * 1e-9 >= options_.chunk_seconds;
  if (k.records.size() >= options_.chunk_bytes || old) flushChunk(k);
}

void Writer::addMetadata(const std::string& name, const std::map<std::string, std::string>& values) {
  if (!file_) return;
  std::string c;
  str(c, name);
  strMap(c, values);
  enqueue({Job::kMetadata, record(Op::kMetadata, c), name, {}});
}

void Writer::flushChunk(OpenChunk& k) {
  if (k.records.empty() || !file_) return;
  Job job{Job::kChunk, "", "", std::move(k)};
  k = OpenChunk{};
  enqueue(std::move(job));
}

void Writer::writeChunk(OpenChunk& k) {
  const std::uint32_t crc = crc32(k.records.data(), k.records.size());
  std::string stored;
  std::string compression;
  if (options_.compress) {
    zbuf_.resize(ZSTD_compressBound(k.records.size()));
    const std::size_t n = ZSTD_compress(zbuf_.data(), zbuf_.size(), k.records.data(), k.records.size(), options_.zstd_level);
    if (!ZSTD_isError(n)) {
      stored.assign(zbuf_.data(), n);
      compression = "zstd";
    }
  }
  if (compression.empty()) stored = k.records;
  std::string c;
  u64(c, k.start_ns);
  u64(c, k.end_ns);
  u64(c, k.records.size());
  u32(c, crc);
  str(c, compression);
  u64(c, stored.size());
  c += stored;
  ChunkIndexEntry e{k.start_ns, k.end_ns, offset_, 0, 0, stored.size(), k.records.size(), {}, compression};
  const std::string chunk_record = record(Op::kChunk, c);
  e.length = chunk_record.size();
  put(chunk_record);
  // Its message indexes, one per channel, right after it.
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : k.index) {
    std::string m;
    u16(m, channel);
    u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      u64(m, t);
      u64(m, at);
    }
    e.index_offsets[channel] = offset_;
    put(record(Op::kMessageIndex, m));
  }
  e.index_length = offset_ - index_start;
  chunk_indexes_.push_back(e);
  std::fflush(file_);
}

void Writer::close() {
  if (!file_) return;
  for (OpenChunk& k : streams_) flushChunk(k);
  // Every chunk written before the summary that indexes them.
  if (worker_.joinable()) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_one();
    worker_.join();
  }
  {
    std::string c;
    u32(c, 0);  // data_section_crc: not computed
    put(record(Op::kDataEnd, c));
  }
  // The summary: schemas, channels, statistics, chunk indexes, metadata
  // indexes, each a group its summary offset names.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::pair<Op, std::pair<std::uint64_t, std::uint64_t>>> groups;  // opcode, (start, length)
  auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = summary_start + summary.size();
    for (const auto& r : records) summary += r;
    groups.push_back({op, {start, summary_start + summary.size() - start}});
  };
  std::vector<std::string> rs;
  for (const auto& s : schemas_) rs.push_back(schemaRecord(s));
  group(Op::kSchema, rs);
  rs.clear();
  for (const auto& ch : channels_) rs.push_back(channelRecord(ch));
  group(Op::kChannel, rs);
  rs.clear();
  {
    std::string c;
    u64(c, messages_);
    u16(c, static_cast<std::uint16_t>(schemas_.size()));
    u32(c, static_cast<std::uint32_t>(channels_.size()));
    u32(c, 0);  // attachments
    u32(c, static_cast<std::uint32_t>(metadata_index_.size()));
    u32(c, static_cast<std::uint32_t>(chunk_indexes_.size()));
    u64(c, start_ns_);
    u64(c, end_ns_);
    std::string counts;
    for (const auto& [ch, n] : channel_counts_) {
      u16(counts, ch);
      u64(counts, n);
    }
    u32(c, static_cast<std::uint32_t>(counts.size()));
    c += counts;
    rs.push_back(record(Op::kStatistics, c));
  }
  group(Op::kStatistics, rs);
  rs.clear();
  for (const auto& e : chunk_indexes_) {
    std::string c;
    u64(c, e.start_ns);
    u64(c, e.end_ns);
    u64(c, e.offset);
    u64(c, e.length);
    std::string offsets;
    for (const auto& [ch, at] : e.index_offsets) {
      u16(offsets, ch);
      u64(offsets, at);
    }
    u32(c, static_cast<std::uint32_t>(offsets.size()));
    c += offsets;
    u64(c, e.index_length);
    str(c, e.compression);
    u64(c, e.compressed);
    u64(c, e.uncompressed);
    rs.push_back(record(Op::kChunkIndex, c));
  }
  group(Op::kChunkIndex, rs);
  rs.clear();
  for (const auto& [at, ln] : metadata_index_) {
    std::string c;
    u64(c, at);
    u64(c, ln.first);
    str(c, ln.second);
    rs.push_back(record(Op::kMetadataIndex, c));
  }
  group(Op::kMetadataIndex, rs);
  put(summary);
  const std::uint64_t summary_offset_start = offset_;
  std::string offsets;
  for (const auto& [op, g] : groups) {
    std::string c;
    u8(c, static_cast<std::uint8_t>(op));
    u64(c, g.first);
    u64(c, g.second);
    offsets += record(Op::kSummaryOffset, c);
  }
  put(offsets);
  // The footer; its CRC covers the summary, the offsets and the footer up
  // to the CRC itself.
  std::string footer;
  u8(footer, static_cast<std::uint8_t>(Op::kFooter));
  u64(footer, 8 + 8 + 4);
  u64(footer, summary.empty() ? 0 : summary_start);
  u64(footer, offsets.empty() ? 0 : summary_offset_start);
  std::uint32_t crc = crc32(summary.data(), summary.size());
  crc = crc32(offsets.data(), offsets.size(), crc);
  crc = crc32(footer.data(), footer.size(), crc);
  u32(footer, crc);
  put(footer);
  put(std::string(reinterpret_cast<const char*>(kMagic), 8));
  if (std::fclose(file_) != 0) failed_ = true;
  file_ = nullptr;
}

void Writer::put(const std::string& bytes) {
  if (!file_ || bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) failed_ = true;
  offset_ += bytes.size();
}

}  // namespace capstan::engine::mcap
