#include "engine/hardware/rdt_protocol.h"

namespace capstan::hardware {
namespace {

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t get32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}

}  // namespace

std::array<std::uint8_t, rdt::kRequestSize> encodeRdtRequest(const RdtRequest& r) {
  std::array<std::uint8_t, rdt::kRequestSize> b{};
  put16(b.data(), r.header);
  put16(b.data() + 2, r.command);
  put32(b.data() + 4, r.sample_count);
  return b;
}

bool decodeRdtRequest(const std::uint8_t* data, std::size_t size, RdtRequest& out) {
  if (size != rdt::kRequestSize) return false;
  out.header = get16(data);
  out.command = get16(data + 2);
  out.sample_count = get32(data + 4);
  return out.header == rdt::kHeader;
}

std::array<std::uint8_t, rdt::kRecordSize> encodeRdtRecord(const RdtRecord& r) {
  std::array<std::uint8_t, rdt::kRecordSize> b{};
  put32(b.data(), r.rdt_sequence);
  put32(b.data() + 4, r.ft_sequence);
  put32(b.data() + 8, r.status);
  for (int i = 0; i < 6; ++i) put32(b.data() + 12 + 4 * i, static_cast<std::uint32_t>(r.counts[i]));
  return b;
}

RdtRecord decodeRdtRecord(const std::uint8_t* data) {
  RdtRecord r;
  r.rdt_sequence = get32(data);
  r.ft_sequence = get32(data + 4);
  r.status = get32(data + 8);
  for (int i = 0; i < 6; ++i) r.counts[i] = static_cast<std::int32_t>(get32(data + 12 + 4 * i));
  return r;
}

std::size_t rdtRecordCount(std::size_t datagram_size) {
  if (datagram_size == 0 || datagram_size % rdt::kRecordSize != 0) return 0;
  return datagram_size / rdt::kRecordSize;
}

}  // namespace capstan::hardware
