#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace capstan::engine {

/// A parsed JSON value (RFC 8259), small and strict: what the MCAP run log's
/// reader needs of its messages. Numbers are doubles; null reads as NaN
/// where a number is asked for.
class JsonValue {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type() const { return type_; }
  bool isNull() const { return type_ == Type::kNull; }
  /// The member `key` of an object, or nullptr (not an object, or absent).
  const JsonValue* get(std::string_view key) const;
  const std::vector<JsonValue>& items() const { return items_; }  ///< an array's (empty otherwise).
  double number() const;             ///< a number, NaN for null; throws std::invalid_argument otherwise.
  bool boolean() const;              ///< throws std::invalid_argument unless a bool.
  const std::string& string() const; ///< throws std::invalid_argument unless a string.

  /// Parses text; throws std::invalid_argument naming the byte and what was
  /// expected. Nesting deeper than 64 is refused.
  static JsonValue parse(std::string_view text);

 private:
  friend class JsonParser;
  Type type_ = Type::kNull;
  bool b_ = false;
  double n_ = 0.0;
  std::string s_;
  std::vector<JsonValue> items_;
  std::vector<std::pair<std::string, JsonValue>> members_;
};

}  // namespace capstan::engine
