#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace capstan::engine::mcap {

/// The MCAP container (https://mcap.dev/spec, major version 0), as far as
/// Capstan writes and reads it: a sequence of records, each an opcode byte,
/// a little-endian u64 content length and the content, between two magics.
/// Strings are a u32 length and UTF-8; maps a u32 byte length and their
/// key-value pairs; byte arrays a u32 (or, a chunk's records, u64) length.
inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, the zlib one) of data, continuing from crc.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string data;
};
struct Metadata {
  std::string name;
  std::map<std::string, std::string> values;
};

/// A file read back, in the order its messages were written.
struct File {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;
  std::vector<Metadata> metadata;
  int chunks = 0;                 ///< chunks read whole.
  /// False when the file ends early (a run killed mid-way): everything up
  /// to the last whole record (chunk) is here, and `recovery` says how much.
  bool complete = true;
  std::string recovery;           ///< for a person: where it ended and what was recovered.
  std::uint64_t size_bytes = 0;
  std::uint64_t recovered_bytes = 0;  ///< the bytes up to the end of the last whole record.
};

/// Reads an MCAP file: its data section record by record, decompressing
/// chunks (zstd or none) and checking their CRC. A file that ends early
/// (truncated at any byte) is read up to its last whole record and marked
/// incomplete. A damaged one (bad magic, unknown compression, a CRC that
/// does not match, a record whose fields overrun it, a message on a channel
/// never defined) throws engine::ConfigError naming the file and the byte
/// offset. Never reads out of bounds.
File readFile(const std::string& path);
/// The same from bytes in memory; `name` stands for the file in errors.
File readBytes(std::string_view bytes, const std::string& name);

/// Channel topic -> id, for a reader looking its channels up.
std::map<std::string, std::uint16_t> channelIds(const File& file);

}  // namespace capstan::engine::mcap
