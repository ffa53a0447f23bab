#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace capstan::hardware {

/// ATI Net F/T Raw Data Transfer (RDT), as ATI's Net F/T manual documents
/// it: UDP port 49152, every field big-endian.
///   request (8 bytes):  uint16 command_header = 0x1234, uint16 command,
///                       uint32 sample_count (0 = stream until stopped)
///   record (36 bytes):  uint32 rdt_sequence, uint32 ft_sequence,
///                       uint32 status, int32 Fx, Fy, Fz, Tx, Ty, Tz (counts)
/// A datagram carries one record (real-time streaming) or several
/// (buffered streaming).
namespace rdt {
constexpr std::uint16_t kHeader = 0x1234;
constexpr std::uint16_t kStopStreaming = 0x0000;
constexpr std::uint16_t kStartRealtime = 0x0002;
constexpr std::uint16_t kStartBuffered = 0x0003;
constexpr std::uint16_t kResetThresholdLatch = 0x0041;
constexpr std::uint16_t kSetSoftwareBias = 0x0042;
constexpr std::size_t kRequestSize = 8;
constexpr std::size_t kRecordSize = 36;
constexpr std::uint16_t kDefaultPort = 49152;
}  // namespace rdt

struct RdtRequest {
  std::uint16_t header = rdt::kHeader;
  std::uint16_t command = rdt::kStopStreaming;
  std::uint32_t sample_count = 0;
};

struct RdtRecord {
  std::uint32_t rdt_sequence = 0;
  std::uint32_t ft_sequence = 0;
  std::uint32_t status = 0;           ///< 0 = healthy; any bit set is a sensor error.
  std::array<std::int32_t, 6> counts{};  ///< Fx Fy Fz Tx Ty Tz in counts.
};

std::array<std::uint8_t, rdt::kRequestSize> encodeRdtRequest(const RdtRequest& r);
/// False unless size == 8 and the header is 0x1234.
bool decodeRdtRequest(const std::uint8_t* data, std::size_t size, RdtRequest& out);
std::array<std::uint8_t, rdt::kRecordSize> encodeRdtRecord(const RdtRecord& r);
/// Decodes the record at data[0, 36). The caller checks the length.
RdtRecord decodeRdtRecord(const std::uint8_t* data);
/// The number of whole records in a datagram, 0 when its length is not a
/// positive multiple of 36 (malformed).
std::size_t rdtRecordCount(std::size_t datagram_size);

}  // namespace capstan::hardware
