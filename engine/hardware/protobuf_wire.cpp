#include "engine/hardware/protobuf_wire.h"

#include <cstring>

namespace capstan::hardware {

double WireField::asDouble() const {
  double d = 0.0;
  static_assert(sizeof(d) == sizeof(varint));
  std::memcpy(&d, &varint, sizeof(d));
  return d;
}

bool WireReader::readVarint(std::uint64_t& v) {
  v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (p_ >= end_) {
      error_ = "truncated varint";
      return false;
    }
    const std::uint8_t b = *p_++;
    v |= static_cast<std::uint64_t>(b & 0x7F) << shift;
    if ((b & 0x80) == 0) return true;
  }
  error_ = "varint longer than 10 bytes";
  return false;
}

bool WireReader::next(WireField& f) {
  if (p_ >= end_ || !error_.empty()) return false;
  std::uint64_t key = 0;
  if (!readVarint(key)) return false;
  const std::uint64_t number = key >> 3;
  if (number == 0 || number > 0x1FFFFFFF) {
    error_ = "invalid field number " + std::to_string(number);
    return false;
  }
  f = WireField{};
  f.number = static_cast<std::uint32_t>(number);
  switch (key & 7) {
    case 0:
      f.type = WireType::kVarint;
      return readVarint(f.varint);
    case 1:
      f.type = WireType::kFixed64;
      if (end_ - p_ < 8) {
        error_ = "truncated 64-bit field " + std::to_string(number);
        return false;
      }
      for (int i = 0; i < 8; ++i) f.varint |= static_cast<std::uint64_t>(p_[i]) << (8 * i);  // little-endian
      p_ += 8;
      return true;
    case 2: {
      f.type = WireType::kLengthDelimited;
      std::uint64_t len = 0;
      if (!readVarint(len)) return false;
      if (len > static_cast<std::uint64_t>(end_ - p_)) {
        error_ = "field " + std::to_string(number) + " claims " + std::to_string(len) + " bytes, " +
                 std::to_string(end_ - p_) + " left";
        return false;
      }
      f.data = p_;
      f.size = static_cast<std::size_t>(len);
      p_ += len;
      return true;
    }
    case 5:
      f.type = WireType::kFixed32;
      if (end_ - p_ < 4) {
        error_ = "truncated 32-bit field " + std::to_string(number);
        return false;
      }
      for (int i = 0; i < 4; ++i) f.varint |= static_cast<std::uint64_t>(p_[i]) << (8 * i);
      p_ += 4;
      return true;
    default:
      error_ = "unsupported wire type " + std::to_string(key & 7) + " (field " + std::to_string(number) + ")";
      return false;
  }
}

void WireWriter::rawVarint(std::uint64_t v) {
  while (v >= 0x80) {
    buf_.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  buf_.push_back(static_cast<std::uint8_t>(v));
}

void WireWriter::key(std::uint32_t number, WireType type) {
  rawVarint((static_cast<std::uint64_t>(number) << 3) | static_cast<std::uint64_t>(type));
}

void WireWriter::varint(std::uint32_t number, std::uint64_t value) {
  key(number, WireType::kVarint);
  rawVarint(value);
}

void WireWriter::fixed64Double(std::uint32_t number, double value) {
  key(number, WireType::kFixed64);
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int i = 0; i < 8; ++i) buf_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

void WireWriter::bytes(std::uint32_t number, const std::vector<std::uint8_t>& payload) {
  key(number, WireType::kLengthDelimited);
  rawVarint(payload.size());
  buf_.insert(buf_.end(), payload.begin(), payload.end());
}

bool appendDoubles(const WireField& f, std::vector<double>& out) {
  if (f.type == WireType::kFixed64) {
    out.push_back(f.asDouble());
    return true;
  }
  if (f.type != WireType::kLengthDelimited || f.size % 8 != 0) return false;
  for (std::size_t i = 0; i < f.size; i += 8) {
    WireField one;
    one.type = WireType::kFixed64;
    for (int b = 0; b < 8; ++b) one.varint |= static_cast<std::uint64_t>(f.data[i + b]) << (8 * b);
    out.push_back(one.asDouble());
  }
  return true;
}

}  // namespace capstan::hardware
