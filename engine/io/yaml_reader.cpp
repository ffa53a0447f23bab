#include "engine/io/yaml_reader.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <algorithm>
#include <vector>

namespace capstan::engine {
namespace {
std::string show(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}
std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

YamlMap::YamlMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) {
    throw ConfigError(file_, path_, "expected a map of fields, got " + show(node_) + where(node_));
  }
  // YAML lookups return the first of repeated keys: refuse them instead.
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second) {
      throw ConfigError(file_, field(k), "appears twice in the same map" + where(kv.first));
    }
  }
}

YamlMap YamlMap::loadFile(const std::string& file) { return loadString(readConfigText(file), file); }

YamlMap YamlMap::loadString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, "", "not valid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(name, "", "the top level must be a map of fields");
  return YamlMap(root, name, "");
}

std::string YamlMap::where(const YAML::Node& n) const {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

void YamlMap::fail(const std::string& key, const std::string& what) const {
  // The key's own line: an empty value's mark is the next token's, lines on.
  for (const auto& kv : node_) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) throw ConfigError(file_, field(key), what + where(kv.first));
  }
  const YAML::Node n = node_[key];
  throw ConfigError(file_, field(key), what + (n ? where(n) : where(node_)));
}

bool YamlMap::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

namespace {
// Edit distance, to point at the likely typo of a missing field.
size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

YAML::Node YamlMap::get(const std::string& key) {
  const YAML::Node n = node_[key];
  if (!n) {
    // A near spelling in the file is likely the missing field misspelt; on
    // short names (T_n, W_s) two edits make any name near, so one edit there.
    std::string hint;
    const size_t near = std::max<size_t>(1, std::min<size_t>(2, key.size() / 3));
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (k != key && editDistance(k, key) <= near) hint = "; is '" + field(k) + "' a misspelling of it?";
    }
    throw ConfigError(file_, field(key), "missing (required)" + hint + where(node_));
  }
  used_.insert(key);
  return n;
}

double YamlMap::number(const std::string& key) {
  const YAML::Node n = get(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    fail(key, "expected a finite number, got " + show(n));
  }
  return v;
}

double YamlMap::numberIn(const std::string& key, double lo, double hi) {
  const double v = number(key);
  if (v < lo || v > hi) fail(key, "value " + fmt(v) + " is outside [" + fmt(lo) + ", " + fmt(hi) + "]");
  return v;
}

double YamlMap::positive(const std::string& key) {
  const double v = number(key);
  if (!(v > 0.0)) fail(key, "value " + fmt(v) + " must be > 0");
  return v;
}

double YamlMap::nonNegative(const std::string& key) {
  const double v = number(key);
  if (v < 0.0) fail(key, "value " + fmt(v) + " must be >= 0");
  return v;
}

int YamlMap::integer(const std::string& key, int lo) {
  const YAML::Node n = get(key);
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v) ||
      v > std::numeric_limits<int>::max() || v < std::numeric_limits<int>::min()) {
    fail(key, "expected an integer, got " + show(n));
  }
  if (v < lo) fail(key, "value " + std::to_string(v) + " must be >= " + std::to_string(lo));
  return static_cast<int>(v);
}

std::string YamlMap::text(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, "expected text, got " + show(n));
  return n.Scalar();
}

std::string YamlMap::choice(const std::string& key, const std::vector<std::string>& allowed) {
  const std::string v = text(key);
  for (const auto& a : allowed) {
    if (v == a) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "value '" + v + "' is not one of: " + list);
}

bool YamlMap::flag(const std::string& key) {
  const YAML::Node n = get(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "expected true or false, got " + show(n));
  return v;
}

std::vector<double> YamlMap::numbers(const std::string& key, int count) {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers, got " + show(n));
  if (count >= 0 && static_cast<int>(n.size()) != count) {
    fail(key, "expected " + std::to_string(count) + " numbers, got " + std::to_string(n.size()));
  }
  std::vector<double> out;
  for (const auto& e : n) {
    double v = 0.0;
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, v) || !std::isfinite(v)) {
      fail(key, "expected a list of finite numbers, found " + show(e));
    }
    out.push_back(v);
  }
  return out;
}

Eigen::Vector3d YamlMap::vec3(const std::string& key) {
  const auto v = numbers(key, 3);
  return {v[0], v[1], v[2]};
}

YamlMap YamlMap::map(const std::string& key) { return YamlMap(get(key), file_, field(key)); }

std::vector<YamlMap> YamlMap::list(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list, got " + show(n));
  std::vector<YamlMap> out;
  for (size_t i = 0; i < n.size(); ++i) out.emplace_back(n[i], file_, field(key) + "[" + std::to_string(i) + "]");
  return out;
}

void YamlMap::done() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!used_.count(k)) {
      throw ConfigError(file_, field(k), "unknown field (value " + show(kv.second) + ")" + where(kv.first));
    }
  }
}

}  // namespace capstan::engine
