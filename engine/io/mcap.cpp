#include "engine/io/mcap.h"

#include "engine/io/config_error.h"

#include <zstd.h>

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

namespace capstan::engine::mcap {
namespace {

std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

// A little-endian unsigned integer of v's bytes (at most 8).
std::uint64_t le(std::string_view v) {
  std::uint64_t x = 0;
  for (std::size_t i = v.size(); i-- > 0;) x = (x << 8) | static_cast<unsigned char>(v[i]);
  return x;
}

// A malformed field at an offset: the one error a damaged file gets.
struct Damaged {
  std::uint64_t offset;
  std::string what;
};

// Little-endian fields of one record's content, bounds-checked: a read past
// its end throws Damaged at the record's offset.
class Fields {
 public:
  Fields(std::string_view bytes, std::uint64_t file_offset, const char* record)
      : b_(bytes), base_(file_offset), record_(record) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(take(1)[0]); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(take(2))); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(take(4))); }
  std::uint64_t u64() { return le(take(8)); }
  std::string str() { return std::string(take(u32())); }
  std::string_view bytes32() { return take(u32()); }
  std::string_view bytes64() { return take(u64()); }
  std::string_view rest() { return take(b_.size() - at_); }
  std::map<std::string, std::string> strMap() {
    const std::uint32_t n = u32();
    Fields m(take(n), base_ + at_ - n, record_);
    std::map<std::string, std::string> out;
    while (!m.done()) {
      std::string k = m.str();
      out[k] = m.str();
    }
    return out;
  }
  bool done() const { return at_ >= b_.size(); }

 private:
  std::string_view take(std::uint64_t n) {
    if (n > b_.size() - at_) {
      throw Damaged{base_ + at_, std::string("a field of the ") + record_ + " record runs past its end (" + std::to_string(n) +
                                     " bytes wanted, " + std::to_string(b_.size() - at_) + " left)"};
    }
    const std::string_view v = b_.substr(at_, n);
    at_ += n;
    return v;
  }
  std::string_view b_;
  std::uint64_t at_ = 0, base_;
  const char* record_;
};


// The records of a data section (or of a chunk), handed to `on` one by one.
// Returns the offset after the last whole record; `ended_early` when the
// bytes end inside a record (a truncated file).
template <typename On>
std::uint64_t forEachRecord(std::string_view b, std::uint64_t base, bool& ended_early, On on) {
  std::uint64_t at = 0;
  ended_early = false;
  while (at < b.size()) {
    if (b.size() - at < 9) {
      ended_early = true;
      return at;
    }
    const auto op = static_cast<std::uint8_t>(b[at]);
    const std::uint64_t len = le(b.substr(at + 1, 8));
    if (len > b.size() - at - 9) {
      ended_early = true;
      return at;
    }
    if (!on(static_cast<Op>(op), b.substr(at + 9, len), base + at)) return at + 9 + len;
    at += 9 + len;
  }
  return at;
}

void readInner(File& f, Op op, std::string_view content, std::uint64_t offset, bool in_chunk) {
  switch (op) {
    case Op::kSchema: {
      Fields r(content, offset + 9, "Schema");
      Schema s;
      s.id = r.u16();
      s.name = r.str();
      s.encoding = r.str();
      s.data = std::string(r.bytes32());
      if (s.id == 0) throw Damaged{offset, "a Schema record with id 0"};
      f.schemas[s.id] = std::move(s);
      break;
    }
    case Op::kChannel: {
      Fields r(content, offset + 9, "Channel");
      Channel c;
      c.id = r.u16();
      c.schema_id = r.u16();
      c.topic = r.str();
      c.message_encoding = r.str();
      c.metadata = r.strMap();
      if (c.schema_id != 0 && !f.schemas.count(c.schema_id)) {
        throw Damaged{offset, "channel '" + c.topic + "' names schema " + std::to_string(c.schema_id) + ", never defined"};
      }
      f.channels[c.id] = std::move(c);
      break;
    }
    case Op::kMessage: {
      Fields r(content, offset + 9, "Message");
      Message m;
      m.channel_id = r.u16();
      m.sequence = r.u32();
      m.log_time_ns = r.u64();
      m.publish_time_ns = r.u64();
      m.data = std::string(r.rest());
      if (!f.channels.count(m.channel_id)) {
        throw Damaged{offset, "a message on channel " + std::to_string(m.channel_id) + ", never defined"};
      }
      f.messages.push_back(std::move(m));
      break;
    }
    case Op::kHeader:
    case Op::kFooter:
    case Op::kChunk:
      if (in_chunk) throw Damaged{offset, "record type " + std::to_string(static_cast<int>(op)) + " inside a chunk"};
      break;
    default:
      break;  // indexes, attachments, statistics: not needed to read the messages
  }
}

void readChunk(File& f, std::string_view content, std::uint64_t offset) {
  Fields r(content, offset + 9, "Chunk");
  r.u64();  // message_start_time
  r.u64();  // message_end_time
  const std::uint64_t uncompressed_size = r.u64();
  const std::uint32_t crc = r.u32();
  const std::string compression = r.str();
  const std::string_view records = r.bytes64();
  std::string plain;
  if (compression.empty()) {
    plain = std::string(records);
  } else if (compression == "zstd") {
    // Bounded before anything is allocated: a chunk's records up to 64 MiB
    // (ours are 512 kB, other writers' a few MB), and a zstd frame that
    // states its size must state the chunk's.
    constexpr std::uint64_t kMaxChunk = std::uint64_t(64) << 20;
    if (uncompressed_size > kMaxChunk) {
      throw Damaged{offset, "a chunk claims " + std::to_string(uncompressed_size) + " bytes of records (at most 64 MiB are read)"};
    }
    const unsigned long long framed = ZSTD_getFrameContentSize(records.data(), records.size());
    if (framed == ZSTD_CONTENTSIZE_ERROR || (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != uncompressed_size)) {
      throw Damaged{offset, "the chunk's zstd frame does not hold the " + std::to_string(uncompressed_size) + " bytes it claims"};
    }
    plain.resize(uncompressed_size);
    const std::size_t n = ZSTD_decompress(plain.data(), plain.size(), records.data(), records.size());
    if (ZSTD_isError(n) || n != uncompressed_size) {
      throw Damaged{offset, std::string("the chunk does not decompress: ") +
                                (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "its size differs from the one stated")};
    }
  } else {
    throw Damaged{offset, "unknown chunk compression '" + compression + "' (this reader: zstd or none)"};
  }
  if (plain.size() != uncompressed_size) throw Damaged{offset, "the chunk's size differs from the one stated"};
  if (crc != 0 && crc32(plain.data(), plain.size()) != crc) throw Damaged{offset, "the chunk's CRC does not match its records"};
  bool early = false;
  // Inner offsets name the chunk (they are not file offsets).
  forEachRecord(plain, offset, early, [&](Op op, std::string_view c, std::uint64_t) {
    readInner(f, op, c, offset, true);
    return true;
  });
  if (early) throw Damaged{offset, "the chunk's last record runs past its end"};
  ++f.chunks;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = makeCrcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

File readBytes(std::string_view b, const std::string& name) {
  File f;
  f.size_bytes = b.size();
  auto fail = [&](std::uint64_t offset, const std::string& what) -> ConfigError {
    return ConfigError(name, "", "byte " + std::to_string(offset) + ": " + what);
  };
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 8) != 0) {
    if (b.size() < 8 && std::memcmp(b.data(), kMagic, b.size()) == 0) {
      throw fail(0, "the file ends inside the MCAP magic (" + std::to_string(b.size()) + " bytes): nothing to recover");
    }
    throw fail(0, "not an MCAP file (its first 8 bytes are not the MCAP magic)");
  }
  bool early = false, ended = false;
  try {
    const std::uint64_t end = forEachRecord(b.substr(8), 8, early, [&](Op op, std::string_view c, std::uint64_t at) {
      if (at == 8 && op != Op::kHeader) throw Damaged{at, "the first record is not the Header"};
      switch (op) {
        case Op::kHeader: {
          Fields r(c, at + 9, "Header");
          f.profile = r.str();
          f.library = r.str();
          break;
        }
        case Op::kChunk:
          readChunk(f, c, at);
          break;
        case Op::kMetadata: {
          Fields r(c, at + 9, "Metadata");
          Metadata m;
          m.name = r.str();
          m.values = r.strMap();
          f.metadata.push_back(std::move(m));
          break;
        }
        case Op::kDataEnd:
          ended = true;
          return false;  // the summary follows; everything we need is read
        default:
          if (static_cast<std::uint8_t>(op) == 0 || static_cast<std::uint8_t>(op) > 0x0F) {
            throw Damaged{at, "unknown record type " + std::to_string(static_cast<int>(op))};
          }
          readInner(f, op, c, at, false);
      }
      return true;
    });
    f.recovered_bytes = 8 + end;
  } catch (const Damaged& d) {
    throw fail(d.offset, d.what);
  }
  if (!ended) {
    f.complete = false;
    std::ostringstream s;
    s << "the file ends at byte " << b.size() << (early ? " inside a record" : " before its Data End record")
      << ": recovered " << f.messages.size() << " messages in " << f.chunks << " whole chunks, up to byte "
      << f.recovered_bytes << " (" << (b.size() ? 100 * f.recovered_bytes / b.size() : 0) << " % of the file)";
    f.recovery = s.str();
  } else if (b.size() < 8 + 8 || std::memcmp(b.data() + b.size() - 8, kMagic, 8) != 0) {
    f.complete = false;
    f.recovery = "the file ends in its summary at byte " + std::to_string(b.size()) + ": every message was recovered (" +
                 std::to_string(f.messages.size()) + ")";
  }
  return f;
}

File readFile(const std::string& path) {
  requireReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return readBytes(s.str(), path);
}

std::map<std::string, std::uint16_t> channelIds(const File& file) {
  std::map<std::string, std::uint16_t> ids;
  for (const auto& [id, c] : file.channels) ids[c.topic] = id;
  return ids;
}

}  // namespace capstan::engine::mcap
