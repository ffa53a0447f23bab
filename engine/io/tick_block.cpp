// The /ticks block: its series tables, protobuf's wire format (encode and a
// bounds-checked decode naming byte offsets), and the FileDescriptorSet that
// describes it. Over 400 lines because the format, its checks and its schema
// are written in one place.
#include "engine/io/tick_block.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace capstan::engine::tick_block {
namespace {

// The TickBlock message's own fields besides its top series.
constexpr int kFirstTick = 1, kTicks = 2, kRight = 3, kLeft = 4, kEngine = 5, kTruth = 6, kPipelineState = 7,
              kPrimitive = 8;
constexpr int kTextTick = 1, kTextText = 2;
constexpr std::uint32_t kMaxTicks = 1u << 20;
constexpr double kMaxCount = 4.6e18;  // |count| below 2^62

// --- protobuf's wire format ---------------------------------------------
enum Wire { kVarint = 0, kI64 = 1, kLen = 2, kI32 = 5 };

void varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out += static_cast<char>((v & 0x7f) | 0x80);
    v >>= 7;
  }
  out += static_cast<char>(v);
}
void tag(std::string& out, int field, Wire w) { varint(out, (static_cast<std::uint64_t>(field) << 3) | w); }
void lenField(std::string& out, int field, const std::string& bytes) {
  tag(out, field, kLen);
  varint(out, bytes.size());
  out += bytes;
}
void varintField(std::string& out, int field, std::uint64_t v) {
  tag(out, field, kVarint);
  varint(out, v);
}
std::uint64_t zigzag(std::int64_t v) { return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63); }
std::int64_t unzigzag(std::uint64_t n) { return static_cast<std::int64_t>((n >> 1) ^ (~(n & 1) + 1)); }

// Reads one message's fields, bounds-checked; errors name the byte offset
// from the start of the block.
class Reader {
 public:
  Reader(std::string_view b, std::size_t base, const char* message) : b_(b), base_(base), message_(message) {}
  bool done() const { return at_ >= b_.size(); }
  std::size_t offset() const { return base_ + at_; }
  std::uint64_t varint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (at_ >= b_.size()) fail("a varint runs past the end of the " + std::string(message_));
      const auto byte = static_cast<unsigned char>(b_[at_++]);
      v |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return v;
    }
    fail("a varint longer than 10 bytes");
  }
  std::string_view bytes() {
    const std::uint64_t n = varint();
    if (n > b_.size() - at_) {
      fail("a field of " + std::to_string(n) + " bytes runs past the end of the " + message_ + " (" +
           std::to_string(b_.size() - at_) + " left)");
    }
    const std::string_view v = b_.substr(at_, n);
    at_ += n;
    return v;
  }
  void skip(int wire) {
    switch (wire) {
      case kVarint: varint(); return;
      case kI64: take(8); return;
      case kLen: bytes(); return;
      case kI32: take(4); return;
      default: fail("wire type " + std::to_string(wire) + " is not one protobuf has");
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument("byte " + std::to_string(offset()) + " of a " + kSchemaName + ": " + what);
  }

 private:
  void take(std::size_t n) {
    if (n > b_.size() - at_) fail("a fixed field runs past the end of the " + std::string(message_));
    at_ += n;
  }
  std::string_view b_;
  std::size_t base_, at_ = 0;
  const char* message_;
};

std::int64_t quantise(double v, double quantum) {
  const double c = std::nearbyint(v / quantum);
  if (!std::isfinite(c)) return 0;
  return static_cast<std::int64_t>(std::clamp(c, -kMaxCount, kMaxCount));
}

// One series' counts: component after component, each delta-coded.
std::string packSeries(const std::vector<double>& values, int width, const Series& s) {
  std::string out;
  const std::size_t ticks = width > 0 ? values.size() / static_cast<std::size_t>(width) : 0;
  std::vector<std::int64_t> c(ticks);
  for (int k = 0; k < width; ++k) {
    for (std::size_t t = 0; t < ticks; ++t) c[t] = quantise(values[t * width + k], s.quantum);
    for (int o = 0; o < s.order; ++o) {
      for (std::size_t t = ticks; t-- > 1;) c[t] = static_cast<std::int64_t>(static_cast<std::uint64_t>(c[t]) - static_cast<std::uint64_t>(c[t - 1]));
    }
    for (std::int64_t v : c) varint(out, zigzag(v));
  }
  return out;
}

// A width-0 series (the joints) has as many components as values per tick.
std::string encodeGroup(const Group& g, const std::vector<Series>& spec, std::uint32_t ticks) {
  std::string out;
  for (std::size_t s = 0; s < spec.size() && s < g.values.size(); ++s) {
    if (g.values[s].empty() || ticks == 0) continue;
    const int w = spec[s].width > 0 ? spec[s].width : static_cast<int>(g.values[s].size() / ticks);
    lenField(out, spec[s].field, packSeries(g.values[s], w, spec[s]));
  }
  return out;
}

// The series of one message read back into `g`; fields it does not know are
// skipped (a newer writer's), a known one of the wrong wire type is an error.
void decodeSeriesField(Reader& r, int wire, std::vector<std::int64_t>& counts) {
  if (wire == kVarint) {
    counts.push_back(unzigzag(r.varint()));
    return;
  }
  if (wire != kLen) r.fail("a series field with wire type " + std::to_string(wire) + " (packed sint64 expected)");
  const std::string_view payload = r.bytes();
  Reader p(payload, r.offset() - payload.size(), "series");
  while (!p.done()) counts.push_back(unzigzag(p.varint()));
}

int seriesIndex(const std::vector<Series>& spec, int field) {
  for (std::size_t i = 0; i < spec.size(); ++i) {
    if (spec[i].field == field) return static_cast<int>(i);
  }
  return -1;
}

// Counts -> values for every series of spec; `where` names the message.
void finishGroup(const std::vector<std::vector<std::int64_t>>& counts, const std::vector<Series>& spec, std::uint32_t ticks,
                 const Reader& r, const std::string& where, Group& g) {
  g.values.assign(spec.size(), {});
  for (std::size_t s = 0; s < spec.size(); ++s) {
    const std::vector<std::int64_t>& c = counts[s];
    const std::string field = where + "." + spec[s].name;
    if (c.empty() && spec[s].width == 0) continue;  // an arm without joints yet (no EGM message)
    if (c.empty()) r.fail("series " + field + " is missing");
    if (ticks == 0 || c.size() % ticks != 0 || (spec[s].width > 0 && c.size() != ticks * static_cast<std::size_t>(spec[s].width))) {
      r.fail("series " + field + " has " + std::to_string(c.size()) + " counts for " + std::to_string(ticks) + " ticks" +
             (spec[s].width > 0 ? " of " + std::to_string(spec[s].width) : ""));
    }
    const std::size_t width = c.size() / ticks;
    std::vector<double>& v = g.values[s];
    v.resize(c.size());
    std::vector<std::uint64_t> u(ticks);  // unsigned: a damaged series wraps, never overflows
    for (std::size_t k = 0; k < width; ++k) {
      for (std::size_t t = 0; t < ticks; ++t) u[t] = static_cast<std::uint64_t>(c[k * ticks + t]);
      for (int o = 0; o < spec[s].order; ++o) {
        for (std::size_t t = 1; t < ticks; ++t) u[t] += u[t - 1];
      }
      for (std::size_t t = 0; t < ticks; ++t) v[t * width + k] = static_cast<double>(static_cast<std::int64_t>(u[t])) * spec[s].quantum;
    }
  }
}

Group decodeGroup(std::string_view bytes, std::size_t base, const std::vector<Series>& spec, std::uint32_t ticks,
                  const std::string& where) {
  Reader r(bytes, base, "message");
  std::vector<std::vector<std::int64_t>> counts(spec.size());
  while (!r.done()) {
    const std::uint64_t key = r.varint();
    const int field = static_cast<int>(key >> 3), wire = static_cast<int>(key & 7);
    const int s = seriesIndex(spec, field);
    if (s < 0) {
      r.skip(wire);
    } else {
      decodeSeriesField(r, wire, counts[static_cast<std::size_t>(s)]);
    }
  }
  Group g;
  finishGroup(counts, spec, ticks, r, where, g);
  return g;
}

TextChange decodeText(std::string_view bytes, std::size_t base) {
  Reader r(bytes, base, "TextChange");
  TextChange t;
  while (!r.done()) {
    const std::uint64_t key = r.varint();
    const int field = static_cast<int>(key >> 3), wire = static_cast<int>(key & 7);
    if (field == kTextTick && wire == kVarint) {
      const std::uint64_t v = r.varint();
      if (v >= kMaxTicks) r.fail("a text change at tick " + std::to_string(v));
      t.tick = static_cast<std::uint32_t>(v);
    } else if (field == kTextText && wire == kLen) {
      t.text = std::string(r.bytes());
    } else if (field == kTextTick || field == kTextText) {
      r.fail("TextChange field " + std::to_string(field) + " has wire type " + std::to_string(wire));
    } else {
      r.skip(wire);
    }
  }
  return t;
}

// --- the schema ------------------------------------------------------------
// google/protobuf/descriptor.proto's field numbers and enums, as far as used.
constexpr int kFdsFile = 1;
constexpr int kFileName = 1, kFilePackage = 2, kFileMessage = 4, kFileSyntax = 12;
constexpr int kMsgName = 1, kMsgField = 2;
constexpr int kFieldName = 1, kFieldNumber = 3, kFieldLabel = 4, kFieldType = 5, kFieldTypeName = 6, kFieldJsonName = 10;
constexpr int kLabelOptional = 1, kLabelRepeated = 3;
constexpr int kTypeUint64 = 4, kTypeString = 9, kTypeMessage = 11, kTypeUint32 = 13, kTypeSint64 = 18;

std::string jsonName(const std::string& name) {
  std::string out;
  bool up = false;
  for (char c : name) {
    if (c == '_') {
      up = true;
    } else {
      out += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      up = false;
    }
  }
  return out;
}
std::string fieldProto(const std::string& name, int number, int label, int type, const std::string& type_name = "") {
  std::string f;
  lenField(f, kFieldName, name);
  varintField(f, kFieldNumber, static_cast<std::uint64_t>(number));
  varintField(f, kFieldLabel, static_cast<std::uint64_t>(label));
  varintField(f, kFieldType, static_cast<std::uint64_t>(type));
  if (!type_name.empty()) lenField(f, kFieldTypeName, type_name);
  lenField(f, kFieldJsonName, jsonName(name));
  return f;
}
std::string messageProto(const std::string& name, const std::vector<std::string>& fields) {
  std::string m;
  lenField(m, kMsgName, name);
  for (const std::string& f : fields) lenField(m, kMsgField, f);
  return m;
}
std::string seriesMessage(const std::string& name, const std::vector<Series>& spec, std::vector<std::string> fields = {}) {
  for (const Series& s : spec) fields.push_back(fieldProto(s.name, s.field, kLabelRepeated, kTypeSint64));
  return messageProto(name, fields);
}

void layoutGroup(std::string& out, const char* group, const std::vector<Series>& spec) {
  for (const Series& s : spec) {
    char q[32];
    std::snprintf(q, sizeof q, "%.17g", s.quantum);
    if (out.size() > 1) out += ',';
    out += '"';
    out += group;
    out += s.name;
    out += "\":{\"width\":";
    out += s.width > 0 ? std::to_string(s.width) : std::string("\"joints\"");
    out += ",\"quantum\":";
    out += q;
    out += ",\"unit\":\"";
    out += s.unit;
    out += "\",\"delta_order\":";
    out += std::to_string(s.order);
    out += ",\"description\":\"";
    out += s.description;
    out += "\"}";
  }
}

}  // namespace

const std::vector<Series>& topSeries() {
  static const std::vector<Series> s = {
      {10, "time", 1, 1e-9, 2, "s", "the engine's time since the run started"},
      {11, "truth_valid", 1, 1, 1, "", "1 when the simulator's truth is there this tick"},
      {12, "truth_tension", 2, 1e-5, 1, "N", "the cable's internal force next to the right and the left grasp (truth)"},
  };
  return s;
}
const std::vector<Series>& armSeries() {
  static const std::vector<Series> s = {
      {1, "wrench_time", 1, 1e-9, 2, "s", "time of the sensor sample"},
      {2, "wrench_sequence", 1, 1, 2, "", "the sensor's sample counter"},
      {3, "force", 3, 1e-5, 1, "N", "the raw sensor force in its frame {S} (tool weight and bias in it)"},
      {4, "torque", 3, 1e-6, 1, "N m", "the raw sensor torque in {S}, about its origin"},
      {5, "q", 0, 1e-7, 2, "rad", "joint positions, URDF order"},
      {6, "qdot", 0, 1e-5, 1, "rad/s", "measured joint velocities (the engine uses the twist)"},
      {7, "tcp_position", 3, 1e-8, 2, "m", "the tool centre point in the base frame {B}"},
      {8, "tcp_orientation", 4, 1e-8, 2, "", "its unit quaternion x y z w, {B} from {T}"},
      {9, "sensor_in_tcp_position", 3, 1e-8, 1, "m", "the sensor frame {S} in {T} (constant on one link)"},
      {10, "sensor_in_tcp_orientation", 4, 1e-8, 1, "", "its unit quaternion x y z w, {T} from {S}"},
      {11, "twist", 6, 1e-8, 1, "m/s, rad/s", "the TCP twist in {B}: v x y z, w x y z"},
  };
  return s;
}
const std::vector<Series>& engineSeries() {
  static const std::vector<Series> s = {
      {1, "tension", 2, 1e-5, 1, "N", "the graph's right and left end edge tensions"},
      {2, "estimate_valid", 1, 1, 1, "", "1 while a contact is being estimated"},
      {3, "p", 3, 1e-9, 1, "m", "the active estimate p_hat in {B} (0 none)"},
      {4, "eigenvalues", 3, 1e-15, 1, "m^2", "its covariance's eigenvalues, ascending (0 none)"},
      {5, "error_valid", 1, 1, 1, "", "1 when the estimate has an error against the truth"},
      {6, "error", 3, 1e-5, 1, "mm", "p_hat minus the truth (0 none)"},
  };
  return s;
}
const std::vector<Series>& truthSeries() {
  static const std::vector<Series> s = {
      {1, "in_contact", 1, 1, 1, "", "1 while the cable touches the element"},
      {2, "contact_ticks", 1, 1, 2, "", "ticks in contact so far"},
      {3, "mean", 3, 1e-8, 2, "m", "running mean of the DLO's point at the contact, in {B}"},
      {4, "now", 3, 1e-8, 2, "m", "the DLO's point at the contact this tick"},
      {5, "surface_now", 3, 1e-8, 2, "m", "the contacted surface this tick"},
  };
  return s;
}

Block emptyBlock(std::size_t truth_elements) {
  Block b;
  b.top.values.assign(topSeries().size(), {});
  b.right.values.assign(armSeries().size(), {});
  b.left.values.assign(armSeries().size(), {});
  b.engine.values.assign(engineSeries().size(), {});
  b.truth.assign(truth_elements, Group{std::vector<std::vector<double>>(truthSeries().size())});
  return b;
}

std::string encode(const Block& b) {
  std::string out;
  varintField(out, kFirstTick, b.first_tick);
  varintField(out, kTicks, b.ticks);
  lenField(out, kRight, encodeGroup(b.right, armSeries(), b.ticks));
  lenField(out, kLeft, encodeGroup(b.left, armSeries(), b.ticks));
  lenField(out, kEngine, encodeGroup(b.engine, engineSeries(), b.ticks));
  for (const Group& t : b.truth) lenField(out, kTruth, encodeGroup(t, truthSeries(), b.ticks));
  for (const auto* list : {&b.pipeline_state, &b.primitive}) {
    for (const TextChange& c : *list) {
      std::string m;
      varintField(m, kTextTick, c.tick);
      lenField(m, kTextText, c.text);
      lenField(out, list == &b.pipeline_state ? kPipelineState : kPrimitive, m);
    }
  }
  out += encodeGroup(b.top, topSeries(), b.ticks);
  return out;
}

Block decode(std::string_view message) {
  Reader r(message, 0, "TickBlock");
  Block b;  // ticks stays 0 until its field is read (0 is refused there)
  // Nested messages are decoded once the tick count is known (it may come last).
  std::vector<std::pair<int, std::pair<std::size_t, std::string_view>>> nested;
  std::vector<std::vector<std::int64_t>> top(topSeries().size());
  while (!r.done()) {
    const std::uint64_t key = r.varint();
    const int field = static_cast<int>(key >> 3), wire = static_cast<int>(key & 7);
    if (field == kFirstTick || field == kTicks) {
      if (wire != kVarint) r.fail("field " + std::to_string(field) + " has wire type " + std::to_string(wire));
      const std::uint64_t v = r.varint();
      if (field == kFirstTick) {
        b.first_tick = v;
      } else {
        if (v == 0 || v > kMaxTicks) r.fail("a block of " + std::to_string(v) + " ticks");
        b.ticks = static_cast<std::uint32_t>(v);
      }
    } else if (field >= kRight && field <= kPrimitive) {
      if (wire != kLen) r.fail("field " + std::to_string(field) + " has wire type " + std::to_string(wire) + " (a message expected)");
      const std::string_view m = r.bytes();
      nested.push_back({field, {r.offset() - m.size(), m}});
    } else if (const int s = seriesIndex(topSeries(), field); s >= 0) {
      decodeSeriesField(r, wire, top[static_cast<std::size_t>(s)]);
    } else {
      r.skip(wire);
    }
  }
  if (b.ticks == 0) r.fail("field 'ticks' is missing");
  finishGroup(top, topSeries(), b.ticks, r, "TickBlock", b.top);
  bool right = false, left = false, engine = false;
  for (const auto& [field, at] : nested) {
    const auto& [base, m] = at;
    switch (field) {
      case kRight: b.right = decodeGroup(m, base, armSeries(), b.ticks, "right"); right = true; break;
      case kLeft: b.left = decodeGroup(m, base, armSeries(), b.ticks, "left"); left = true; break;
      case kEngine: b.engine = decodeGroup(m, base, engineSeries(), b.ticks, "engine"); engine = true; break;
      case kTruth: b.truth.push_back(decodeGroup(m, base, truthSeries(), b.ticks, "truth[" + std::to_string(b.truth.size()) + "]")); break;
      default: {
        TextChange t = decodeText(m, base);
        if (t.tick >= b.ticks) r.fail("a text change at tick " + std::to_string(t.tick) + " of a block of " + std::to_string(b.ticks));
        (field == kPipelineState ? b.pipeline_state : b.primitive).push_back(std::move(t));
      }
    }
  }
  if (!right || !left || !engine) r.fail(std::string("message '") + (!right ? "right" : !left ? "left" : "engine") + "' is missing");
  return b;
}

const std::string& descriptorSet() {
  static const std::string fds = [] {
    std::string file;
    lenField(file, kFileName, "capstan/tick_block.proto");
    lenField(file, kFilePackage, "capstan");
    std::vector<std::string> top = {
        fieldProto("first_tick", kFirstTick, kLabelOptional, kTypeUint64),
        fieldProto("ticks", kTicks, kLabelOptional, kTypeUint32),
        fieldProto("right", kRight, kLabelOptional, kTypeMessage, ".capstan.ArmTicks"),
        fieldProto("left", kLeft, kLabelOptional, kTypeMessage, ".capstan.ArmTicks"),
        fieldProto("engine", kEngine, kLabelOptional, kTypeMessage, ".capstan.EngineTicks"),
        fieldProto("truth", kTruth, kLabelRepeated, kTypeMessage, ".capstan.TruthTicks"),
        fieldProto("pipeline_state", kPipelineState, kLabelRepeated, kTypeMessage, ".capstan.TextChange"),
        fieldProto("primitive", kPrimitive, kLabelRepeated, kTypeMessage, ".capstan.TextChange"),
    };
    lenField(file, kFileMessage, seriesMessage("TickBlock", topSeries(), top));
    lenField(file, kFileMessage, seriesMessage("ArmTicks", armSeries()));
    lenField(file, kFileMessage, seriesMessage("EngineTicks", engineSeries()));
    lenField(file, kFileMessage, seriesMessage("TruthTicks", truthSeries()));
    lenField(file, kFileMessage,
             messageProto("TextChange", {fieldProto("tick", kTextTick, kLabelOptional, kTypeUint32),
                                         fieldProto("text", kTextText, kLabelOptional, kTypeString)}));
    lenField(file, kFileSyntax, "proto3");
    std::string set;
    lenField(set, kFdsFile, file);
    return set;
  }();
  return fds;
}

std::string layoutJson() {
  std::string out = "{";
  layoutGroup(out, "", topSeries());
  layoutGroup(out, "right.", armSeries());
  layoutGroup(out, "left.", armSeries());
  layoutGroup(out, "engine.", engineSeries());
  layoutGroup(out, "truth[].", truthSeries());
  return out + "}";
}

}  // namespace capstan::engine::tick_block
