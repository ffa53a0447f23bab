#include "engine/io/json_value.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace capstan::engine {

class JsonParser {
 public:
  explicit JsonParser(std::string_view t) : t_(t) {}
  JsonValue document() {
    JsonValue v = value(0);
    space();
    if (at_ != t_.size()) fail("the end of the text");
    return v;
  }

 private:
  [[noreturn]] void fail(const char* expected) const {
    throw std::invalid_argument("byte " + std::to_string(at_) + ": expected " + expected);
  }
  void space() {
    while (at_ < t_.size() && (t_[at_] == ' ' || t_[at_] == '\n' || t_[at_] == '\r' || t_[at_] == '\t')) ++at_;
  }
  bool literal(std::string_view w) {
    if (t_.substr(at_, w.size()) != w) return false;
    at_ += w.size();
    return true;
  }
  JsonValue value(int depth) {
    if (depth > 64) fail("less nesting (at most 64)");
    space();
    if (at_ >= t_.size()) fail("a value");
    JsonValue v;
    const char c = t_[at_];
    if (c == '{') {
      ++at_;
      v.type_ = JsonValue::Type::kObject;
      space();
      if (at_ < t_.size() && t_[at_] == '}') {
        ++at_;
        return v;
      }
      for (;;) {
        space();
        if (at_ >= t_.size() || t_[at_] != '"') fail("a member name");
        std::string k = str();
        space();
        if (at_ >= t_.size() || t_[at_] != ':') fail("':'");
        ++at_;
        v.members_.emplace_back(std::move(k), value(depth + 1));
        space();
        if (at_ < t_.size() && t_[at_] == ',') {
          ++at_;
          continue;
        }
        if (at_ < t_.size() && t_[at_] == '}') {
          ++at_;
          return v;
        }
        fail("',' or '}'");
      }
    }
    if (c == '[') {
      ++at_;
      v.type_ = JsonValue::Type::kArray;
      space();
      if (at_ < t_.size() && t_[at_] == ']') {
        ++at_;
        return v;
      }
      for (;;) {
        v.items_.push_back(value(depth + 1));
        space();
        if (at_ < t_.size() && t_[at_] == ',') {
          ++at_;
          continue;
        }
        if (at_ < t_.size() && t_[at_] == ']') {
          ++at_;
          return v;
        }
        fail("',' or ']'");
      }
    }
    if (c == '"') {
      v.type_ = JsonValue::Type::kString;
      v.s_ = str();
      return v;
    }
    if (literal("true")) {
      v.type_ = JsonValue::Type::kBool;
      v.b_ = true;
      return v;
    }
    if (literal("false")) {
      v.type_ = JsonValue::Type::kBool;
      return v;
    }
    if (literal("null")) return v;
    // A number: -?digits[.digits][e[+-]digits]
    const std::size_t start = at_;
    if (at_ < t_.size() && t_[at_] == '-') ++at_;
    auto digits = [&] {
      const std::size_t d = at_;
      while (at_ < t_.size() && t_[at_] >= '0' && t_[at_] <= '9') ++at_;
      return at_ > d;
    };
    if (!digits()) fail("a value");
    if (at_ < t_.size() && t_[at_] == '.') {
      ++at_;
      if (!digits()) fail("digits after '.'");
    }
    if (at_ < t_.size() && (t_[at_] == 'e' || t_[at_] == 'E')) {
      ++at_;
      if (at_ < t_.size() && (t_[at_] == '+' || t_[at_] == '-')) ++at_;
      if (!digits()) fail("an exponent");
    }
    const std::string num(t_.substr(start, at_ - start));
    v.type_ = JsonValue::Type::kNumber;
    v.n_ = std::strtod(num.c_str(), nullptr);
    return v;
  }
  std::string str() {
    ++at_;  // the opening quote
    std::string out;
    while (at_ < t_.size()) {
      const char c = t_[at_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("no control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_ >= t_.size()) break;
      const char e = t_[at_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (t_.size() - at_ < 4) fail("four hex digits");
          unsigned cp = 0;
          for (int k = 0; k < 4; ++k) {
            const char h = t_[at_++];
            cp <<= 4;
            if (h >= '0' && h <= '9') cp |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned>(h - 'A' + 10);
            else fail("a hex digit");
          }
          // UTF-8 (surrogate pairs are kept as two code points' bytes).
          if (cp < 0x80) {
            out += static_cast<char>(cp);
          } else if (cp < 0x800) {
            out += static_cast<char>(0xC0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
          }
          break;
        }
        default: fail("an escape (\\\" \\\\ / b f n r t u)");
      }
    }
    fail("the end of the string");
  }
  std::string_view t_;
  std::size_t at_ = 0;
};

const JsonValue* JsonValue::get(std::string_view key) const {
  for (const auto& [k, v] : members_) {
    if (k == key) return &v;
  }
  return nullptr;
}

double JsonValue::number() const {
  if (type_ == Type::kNull) return std::numeric_limits<double>::quiet_NaN();
  if (type_ != Type::kNumber) throw std::invalid_argument("not a number");
  return n_;
}

bool JsonValue::boolean() const {
  if (type_ != Type::kBool) throw std::invalid_argument("not true or false");
  return b_;
}

const std::string& JsonValue::string() const {
  if (type_ != Type::kString) throw std::invalid_argument("not a string");
  return s_;
}

JsonValue JsonValue::parse(std::string_view text) { return JsonParser(text).document(); }

}  // namespace capstan::engine
