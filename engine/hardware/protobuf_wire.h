#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace capstan::hardware {

/// The protocol-buffers wire format (varint, 64-bit, length-delimited and
/// 32-bit fields), as public in Google's encoding documentation: just what
/// EGM needs, bounds-checked on every byte. We carry our own codec so the
/// decoder is small enough to fuzz and review, and no generated code sits
/// between a UDP datagram and the control loop.
enum class WireType : std::uint8_t { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2, kFixed32 = 5 };

/// One field as read from the wire.
struct WireField {
  std::uint32_t number = 0;
  WireType type = WireType::kVarint;
  std::uint64_t varint = 0;     ///< kVarint; also the raw bits of kFixed64 / kFixed32.
  const std::uint8_t* data = nullptr;  ///< kLengthDelimited: the payload.
  std::size_t size = 0;                ///< kLengthDelimited: its length.
  double asDouble() const;      ///< kFixed64 read as an IEEE double.
};

/// Reads the fields of one message, front to back. next() returns false at
/// the end or on malformed input; error() then says which (empty at a clean
/// end). Never reads outside [data, data + size).
class WireReader {
 public:
  WireReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  bool next(WireField& f);
  const std::string& error() const { return error_; }

 private:
  bool readVarint(std::uint64_t& v);
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::string error_;
};

/// Appends fields to a byte buffer.
class WireWriter {
 public:
  void varint(std::uint32_t number, std::uint64_t value);
  void fixed64Double(std::uint32_t number, double value);
  /// A nested message or bytes.
  void bytes(std::uint32_t number, const std::vector<std::uint8_t>& payload);
  const std::vector<std::uint8_t>& buffer() const { return buf_; }

 private:
  void key(std::uint32_t number, WireType type);
  void rawVarint(std::uint64_t v);
  std::vector<std::uint8_t> buf_;
};

/// Reads a repeated double field: one fixed64 field (unpacked, proto2's
/// default) or a packed run of them. Appends to out; false when malformed.
bool appendDoubles(const WireField& f, std::vector<double>& out);

}  // namespace capstan::hardware
