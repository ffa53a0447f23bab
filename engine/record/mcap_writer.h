#pragma once

#include "engine/io/mcap.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace capstan::engine::mcap {

/// Writes an MCAP file (engine/io/mcap.h): the header, schemas and channels
/// in the data section as they are added, messages in zstd-compressed
/// chunks of about `chunk_bytes` each followed by their message indexes,
/// metadata records, and on close() the data end, a summary (schemas,
/// channels, statistics, chunk and metadata indexes), its offsets and the
/// footer. A chunk reaches the file whole when it is full: a run killed
/// mid-way leaves every chunk but the last readable (readFile recovers them).
/// With `background` (the default) a thread of its own compresses and writes
/// the chunks, in order, so the caller (the engine's tick) never waits for
/// zstd: a 512 kB chunk is 5 to 10 ms of compression on this 2-core VM.
/// Not thread-safe (one caller); never throws after open().
class Writer {
 public:
  struct Options {
    std::string profile;            ///< the header's profile ("" none).
    std::string library = "capstan";
    std::size_t chunk_bytes = 512 * 1024;  ///< uncompressed records per chunk.
    double chunk_seconds = 0.0;     ///< also closes a chunk spanning this much log time (0: no limit).
    int zstd_level = 3;
    bool compress = true;           ///< false: chunks stored as they are.
    bool background = true;         ///< false: the caller compresses and writes.
  };
  Writer() = default;
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer() { close(); }

  /// Opens (truncates) path and writes the magic and header. False with error set.
  bool open(const std::string& path, const Options& options, std::string& error);
  bool isOpen() const { return file_ != nullptr; }
  /// A schema (encoding "jsonschema", ...) and a channel on it; ids from 1.
  /// A channel with `own_chunks` has its messages in chunks of their own
  /// (their time ranges overlap the others'): a stream of like messages
  /// compresses better alone.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {}, bool own_chunks = false);
  /// One message at log time t [ns] (publish time the same).
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, const std::string& data);
  void addMetadata(const std::string& name, const std::map<std::string, std::string>& values);
  /// Flushes the last chunk and writes the summary and footer. Idempotent.
  void close();
  /// Bytes written so far (the file's size once closed).
  std::uint64_t bytesWritten() const { return offset_; }
  bool failed() const { return failed_; }  ///< a write to the file failed.

 private:
  void put(const std::string& bytes);           // to the file, counting the offset
  // An open chunk: its records, time range and per channel (time, offset).
  struct OpenChunk {
    std::string records;
    std::uint64_t start_ns = 0, end_ns = 0;
    std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
  };
  // What reaches the file, in order: records as they are, a metadata record
  // (indexed at its offset), or a chunk to compress with its indexes.
  struct Job {
    enum Kind { kBytes, kMetadata, kChunk } kind;
    std::string bytes, name;
    OpenChunk chunk;
  };
  void flushChunk(OpenChunk& chunk);  // hands a full chunk on (the caller's thread)
  void enqueue(Job job);
  void run();                         // the background thread
  void process(Job& job);             // the file's writer: the thread, or the caller without one
  void writeChunk(OpenChunk& chunk);
  struct ChunkIndexEntry {
    std::uint64_t start_ns, end_ns, offset, length, index_length, compressed, uncompressed;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::string compression;
  };
  Options options_;
  std::FILE* file_ = nullptr;
  std::atomic<std::uint64_t> offset_{0};
  std::atomic<bool> failed_{false};
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stop_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::vector<OpenChunk> streams_ = std::vector<OpenChunk>(1);  // [0]: the channels without chunks of their own
  std::map<std::uint16_t, std::size_t> stream_of_;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<std::pair<std::uint64_t, std::pair<std::uint64_t, std::string>>> metadata_index_;  // offset, (length, name)
  std::uint64_t messages_ = 0, start_ns_ = 0, end_ns_ = 0;
  std::vector<char> zbuf_;
};

}  // namespace capstan::engine::mcap
