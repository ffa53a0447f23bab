// The run log's two writers: RunLogWriter (the MCAP log: the /ticks blocks,
// the JSON channels with their Foxglove scene and frames) and the CSV that
// export-csv makes. Over 400 lines because the scene's entities are written
// field by field as Foxglove's schema has them; they are one concern.
#include "engine/record/run_log_writer.h"

#include "engine/io/json.h"
#include "engine/io/tick_block.h"
#include "engine/record/graph_writer.h"
#include "engine/record/run_log_schemas.h"

#include <Eigen/Eigenvalues>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>

namespace capstan::engine {
namespace {

using namespace run_log_columns;

// A compact JSON text built in place (the log's messages; no DOM per tick).
class Json {
 public:
  Json& open() { return raw('{'); }
  Json& close() {
    if (!s_.empty() && s_.back() == ',') s_.pop_back();
    s_ += "},";
    return *this;
  }
  Json& key(const char* k) {
    s_ += '"';
    s_ += k;
    s_ += "\":";
    return *this;
  }
  Json& num(double v, int digits = 9) {
    if (!std::isfinite(v)) {
      s_ += "null,";
      return *this;
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.*g,", digits, v);
    s_ += b;
    return *this;
  }
  Json& integer(long long v) {
    s_ += std::to_string(v);
    s_ += ',';
    return *this;
  }
  Json& boolean(bool v) {
    s_ += v ? "true," : "false,";
    return *this;
  }
  Json& str(const std::string& v) {
    s_ += '"';
    for (char c : v) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char b[8];
        std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned char>(c));
        s_ += b;
      } else {
        s_ += c;
      }
    }
    s_ += "\",";
    return *this;
  }
  template <typename V>
  Json& vec(const V& v, int digits = 9) {
    s_ += '[';
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (std::isfinite(v[i])) {
        char b[32];
        std::snprintf(b, sizeof b, "%.*g,", digits, v[i]);
        s_ += b;
      } else {
        s_ += "null,";
      }
    }
    if (s_.back() == ',') s_.pop_back();
    s_ += "],";
    return *this;
  }
  Json& openArray() { return raw('['); }
  Json& closeArray() {
    if (!s_.empty() && s_.back() == ',') s_.pop_back();
    s_ += "],";
    return *this;
  }
  std::string text() {
    if (!s_.empty() && s_.back() == ',') s_.pop_back();
    return std::move(s_);
  }

 private:
  Json& raw(char c) {
    s_ += c;
    return *this;
  }
  std::string s_;
};

std::uint64_t ns(double t_s) { return t_s <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(t_s * 1e9)); }

void pose(Json& j, const Eigen::Isometry3d& X) {  // to look at: 1 um, 1e-6 rad (replay reads /ticks)
  const Eigen::Quaterniond q(X.rotation());
  j.open().key("position").vec(X.translation(), 6).key("orientation").vec(Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()), 6).close();
}
void time(Json& j, std::uint64_t t_ns) {
  j.open().key("sec").integer(static_cast<long long>(t_ns / 1000000000ULL)).key("nsec").integer(static_cast<long long>(t_ns % 1000000000ULL)).close();
}
// The scene's and the frames' numbers: 10 um, enough to look at.
void xyz(Json& j, const Eigen::Vector3d& v, int digits = 5) {
  j.open().key("x").num(v.x(), digits).key("y").num(v.y(), digits).key("z").num(v.z(), digits).close();
}
void quat(Json& j, const Eigen::Quaterniond& q) {
  j.open().key("x").num(q.x(), 5).key("y").num(q.y(), 5).key("z").num(q.z(), 5).key("w").num(q.w(), 5).close();
}
void colour(Json& j, double r, double g, double b, double a) {
  j.open().key("r").num(r, 3).key("g").num(g, 3).key("b").num(b, 3).key("a").num(a, 3).close();
}
void scenePose(Json& j, const Eigen::Vector3d& p, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  j.open().key("position");
  xyz(j, p);
  j.key("orientation");
  quat(j, q);
  j.close();
}
// The class colours the console uses.
void classColour(Json& j, FeatureClass c, double a = 1.0) {
  switch (c) {
    case FeatureClass::kUnilateral: colour(j, 0.12, 0.47, 0.71, a); break;
    case FeatureClass::kBilateral: colour(j, 1.0, 0.5, 0.05, a); break;
    case FeatureClass::kFullyConstrained: colour(j, 0.84, 0.15, 0.16, a); break;
    default: colour(j, 0.5, 0.5, 0.5, a); break;
  }
}
// An entity's common fields, its primitive lists follow.
void entity(Json& j, const char* id, std::uint64_t t_ns) {
  j.open().key("timestamp");
  time(j, t_ns);
  j.key("frame_id").str("base").key("id").str(id).key("lifetime");
  time(j, 0);
  j.key("frame_locked").boolean(false).key("metadata").openArray().closeArray();
}
void emptyLists(Json& j, std::initializer_list<const char*> names) {
  for (const char* n : names) j.key(n).openArray().closeArray();
}

// The truth elements' static part, as both logs' meta data has it.
YAML::Node truthYaml(const std::vector<ContactTruth>& truth) {
  YAML::Node out(YAML::NodeType::Sequence);
  for (const ContactTruth& t : truth) {
    YAML::Node tn;
    tn["obstacle"] = t.obstacle;
    tn["element"] = t.element;
    tn["class"] = std::string(toString(t.cls));
    tn["bilateral_index"] = t.bilateral_index;
    tn["surface_radius_m"] = t.surface_radius_m;
    for (int k = 0; k < 3; ++k) tn["surface_axis_point_m"].push_back(t.surface_axis_point_B[k]);
    out.push_back(tn);
  }
  return out;
}

void cellEntity(Json& j, const RunLogMeta& meta, std::uint64_t t);
void graphEntities(Json& j, const Snapshot& s, std::uint64_t t, double max_tension_N);

}  // namespace

bool RunLogWriter::open(const std::string& base, const RunLogMeta& meta, std::string& error) {
  close();  // a log still open gets its last block
  path_ = base + ".mcap";
  meta_ = meta;
  if (meta_.version.empty()) meta_.version = CAPSTAN_VERSION;
  ticks_ = 0;
  last_status_ = -1;
  ch_.clear();
  block_.ticks = 0;
  mcap::Writer::Options opt;
  opt.profile = "";
  opt.library = "capstan " + meta_.version;
  opt.chunk_seconds = kChunkSeconds;
  opt.zstd_level = kZstdLevel;
  if (!mcap_.open(path_, opt, error)) return false;
  const double rate = meta_.control_rate_hz > 0 ? meta_.control_rate_hz : 250.0;
  block_ticks_ = std::max(1L, std::lround(rate / kBlocksPerSecond));
  display_every_ = std::max(1L, std::lround(rate / kDisplayHz));
  block_ = tick_block::emptyBlock(meta.truth.size());
  const std::uint16_t tick_schema = mcap_.addSchema(tick_block::kSchemaName, "protobuf", tick_block::descriptorSet());
  ticks_channel_ = mcap_.addChannel(tick_schema, "/ticks", "protobuf",
                                    {{"layout", tick_block::layoutJson()}, {"block_ticks", std::to_string(block_ticks_)}}, true);
  for (const run_log_schemas::Channel& c : run_log_schemas::channels()) {
    if (c.sim_only && meta.truth.empty() && meta.backend != "sim") continue;
    const std::uint16_t schema = mcap_.addSchema(c.schema_name, "jsonschema", c.schema);
    ch_[c.topic] = mcap_.addChannel(schema, c.topic, "json");
  }
  std::map<std::string, std::string> m;
  m["format"] = "capstan-run-log 3";
  m["backend"] = meta.backend;
  m["control_rate_hz"] = std::to_string(meta.control_rate_hz);
  m["scenario"] = meta.scenario;
  m["scenario_file"] = meta.scenario_file;
  m["hw_config_file"] = meta.hw_config_file;
  m["seed"] = std::to_string(meta.seed);
  m["estimator"] = meta.estimator;
  m["motion"] = meta.motion;
  m["knowledge"] = meta.knowledge;
  m["version"] = meta_.version;
  m["params"] = meta.params_yaml;
  YAML::Node ex(YAML::NodeType::Sequence);
  for (const auto& e : meta.expected_obstacles) ex.push_back(e);
  m["expected_obstacles"] = toJson(ex, 0);
  m["truth"] = toJson(truthYaml(meta.truth), 0);
  YAML::Node obs(YAML::NodeType::Sequence);
  for (const auto& o : meta.obstacles) {
    YAML::Node on;
    on["name"] = o.name;
    on["fixture"] = o.fixture;
    for (int k = 0; k < 3; ++k) on["position_m"].push_back(o.position_B[k]);
    on["radius_m"] = o.radius_m;
    on["height_m"] = o.height_m;
    obs.push_back(on);
  }
  m["obstacles"] = toJson(obs, 0);
  mcap_.addMetadata("capstan", m);
  return !mcap_.failed();
}

void RunLogWriter::write(const Snapshot& s, const Eigen::Vector3d& err) {
  if (!mcap_.isOpen()) return;
  appendTick(s, err);
  const std::uint64_t t = ns(s.t_s);
  const Measurement& m = s.measurement;
  auto put = [&](const char* topic, Json& j) {
    const auto it = ch_.find(topic);
    if (it != ch_.end()) mcap_.write(it->second, t, j.text());
  };
  const bool display = ticks_ % display_every_ == 0;
  const ArmMeasurement* arms[2] = {&m.right, &m.left};
  const Eigen::Vector3d* f_B[2] = {&s.f_R_B, &s.f_L_B};
  const Eigen::Vector3d* tau_B[2] = {&s.tau_R_B, &s.tau_L_B};
  const Eigen::VectorXd* qdot_cmd[2] = {&s.command.qdot_right_rad_s, &s.command.qdot_left_rad_s};
  for (int a = 0; a < 2 && display; ++a) {
    const ArmMeasurement& am = *arms[a];
    Json w;
    w.open().key("t").num(s.t_s, 12).key("raw").open().key("force").vec(am.wrench_S.force_N, 6).key("torque").vec(am.wrench_S.torque_Nm, 6).close();
    w.key("compensated").open().key("force").vec(*f_B[a], 6).key("torque").vec(*tau_B[a], 6).close();
    w.key("sample_time").num(am.wrench_time_s, 12).key("sequence").integer(am.wrench_sequence).close();
    put(a == 0 ? "/wrist/right/wrench" : "/wrist/left/wrench", w);
    Json q;
    q.open().key("t").num(s.t_s, 12).key("position").vec(am.q_rad, 6);
    q.key("command").vec(*qdot_cmd[a], 6).close();
    put(a == 0 ? "/arm/right/joints" : "/arm/left/joints", q);
    Json p;
    p.open().key("t").num(s.t_s, 12).key("tcp");
    pose(p, am.X_BT);
    p.key("twist").vec(am.V_BT, 6).close();
    put(a == 0 ? "/arm/right/poses" : "/arm/left/poses", p);
  }
  if (display) {
    Json c;
    c.open().key("t").num(s.t_s, 12).key("mode").str(s.command.mode == Command::Mode::kCartesianTwist ? "twist" : "joint_velocity");
    c.key("twist_right").vec(s.command.V_right, 6).key("twist_left").vec(s.command.V_left, 6).close();
    put("/command", c);
  }
  if (display) {
    const ActiveEstimate& e = s.estimate;
    Json j;
    j.open().key("t").num(s.t_s, 12).key("valid").boolean(e.valid).key("key").integer(e.key).key("point").integer(e.point_id);
    j.key("class").str(std::string(toString(e.cls))).key("p").vec(e.p_B, 8);
    j.key("P").vec(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(e.P_m2.data()), 5).key("eigenvalues").vec(e.eigenvalues_m2, 5);
    j.key("converged").boolean(e.converged).key("held").boolean(e.held).key("monitor_converged").boolean(e.monitor_converged);
    j.key("bound").num(e.bound_m2, 5).key("error_mm").vec(err, 5).close();
    put("/estimate", j);
  }
  if (display) {
    const auto& edges = s.graph.edges();
    Json j;
    j.open().key("t").num(s.t_s, 12).key("state").str(s.pipeline_state).key("primitive").str(s.primitive);
    j.key("primitive_state").str(std::string(toString(s.primitive_status.state))).key("running").boolean(s.pipeline_running);
    j.key("done").boolean(s.pipeline_done).key("failed").boolean(s.pipeline_failed);
    j.key("tension_right").num(edges.empty() ? 0.0 : edges.front().tension_N, 8);
    j.key("tension_left").num(edges.empty() ? 0.0 : edges.back().tension_N, 8);
    j.key("engine_status").integer(static_cast<int>(s.status)).key("engine_status_text").str(s.status_text).close();
    put("/pipeline", j);
  }
  if (static_cast<int>(m.status) != last_status_ || m.status_text != last_status_text_) {
    Json j;
    j.open().key("t").num(s.t_s, 12).key("status").integer(static_cast<int>(m.status)).key("text").str(m.status_text).close();
    put("/backend/status", j);
    last_status_ = static_cast<int>(m.status);
    last_status_text_ = m.status_text;
  }
  for (const auto& e : s.events) {
    Json j;
    j.open().key("t").num(e.t_s, 12).key("kind").str(std::string(toString(e.kind))).key("point").integer(e.point_id);
    j.key("text").str(e.text).close();
    put("/events", j);
    Json l;
    l.open().key("timestamp");
    time(l, ns(e.t_s));
    const bool bad = e.kind == PipelineEvent::Kind::kFailed;
    l.key("level").integer(bad ? 4 : 2).key("message").str(std::string(toString(e.kind)) + ": " + e.text).key("name").str("pipeline");
    l.key("file").str("").key("line").integer(0).close();
    put("/log", l);
  }
  if (m.truth.valid && display) {
    Json j;
    j.open().key("t").num(s.t_s, 12).key("valid").boolean(true).key("contacts").openArray();
    for (const ContactTruth& c : m.truth.contacts) {
      j.open().key("in_contact").boolean(c.in_contact).key("ticks").integer(c.contact_ticks).key("mean").vec(c.contact_mean_B, 8);
      j.key("now").vec(c.contact_now_B, 7).key("surface_now").vec(c.surface_now_B, 7).close();
    }
    j.closeArray().key("tension_right").num(m.truth.cable_tension_right_N, 8).key("tension_left").num(m.truth.cable_tension_left_N, 8);
    j.close();
    put("/truth", j);
  }
  // The graph, the scene and the frames at their rates (and the graph and
  // scene on every tick with events).
  const double rate = meta_.control_rate_hz > 0 ? meta_.control_rate_hz : 250.0;
  const long every10 = std::max(1L, std::lround(rate / 10.0)), every2 = std::max(1L, std::lround(rate / 2.0)),
             every1 = std::max(1L, std::lround(rate));
  if (ticks_ % every2 == 0 || !s.events.empty()) {
    const auto it = ch_.find("/graph");
    if (it != ch_.end()) mcap_.write(it->second, t, toJson(graphYaml(s.graph), 0));
  }
  if (ticks_ % every10 == 0 || !s.events.empty()) writeScene(s, t, ticks_ % every1 == 0);
  if (ticks_ % every10 == 0) writeFrames(s, t);
  ++ticks_;
}

void RunLogWriter::appendTick(const Snapshot& s, const Eigen::Vector3d& err) {
  const Measurement& m = s.measurement;
  // A block holds one joint count per arm: an arm whose joints appear (the
  // first EGM message) or change starts the next block.
  if (block_.ticks > 0 && (m.right.q_rad.size() != joints_[0] || m.left.q_rad.size() != joints_[1])) flushBlock();
  tick_block::Block& b = block_;
  if (b.ticks == 0) {
    b.first_tick = static_cast<std::uint64_t>(ticks_);
    block_t_ns_ = ns(s.t_s);
    joints_[0] = m.right.q_rad.size();
    joints_[1] = m.left.q_rad.size();
  }
  auto put = [](tick_block::Group& g, std::size_t series, std::initializer_list<double> v) {
    g.values[series].insert(g.values[series].end(), v);
  };
  auto putVec = [](tick_block::Group& g, std::size_t series, const auto& v, Eigen::Index n) {
    for (Eigen::Index k = 0; k < n; ++k) g.values[series].push_back(k < v.size() ? v[k] : 0.0);
  };
  put(b.top, 0, {s.t_s});
  put(b.top, 1, {m.truth.valid ? 1.0 : 0.0});
  put(b.top, 2, {m.truth.cable_tension_right_N, m.truth.cable_tension_left_N});
  const ArmMeasurement* arms[2] = {&m.right, &m.left};
  tick_block::Group* groups[2] = {&b.right, &b.left};
  for (int a = 0; a < 2; ++a) {
    const ArmMeasurement& am = *arms[a];
    tick_block::Group& g = *groups[a];
    const Eigen::Isometry3d X_TS = am.X_BT.inverse() * am.X_BS;
    const Eigen::Quaterniond qt(am.X_BT.rotation()), qs(X_TS.rotation());
    put(g, 0, {am.wrench_time_s});
    put(g, 1, {static_cast<double>(am.wrench_sequence)});
    putVec(g, 2, am.wrench_S.force_N, 3);
    putVec(g, 3, am.wrench_S.torque_Nm, 3);
    putVec(g, 4, am.q_rad, joints_[a]);
    putVec(g, 5, am.qdot_rad_s, joints_[a]);
    putVec(g, 6, am.X_BT.translation(), 3);
    put(g, 7, {qt.x(), qt.y(), qt.z(), qt.w()});
    putVec(g, 8, X_TS.translation(), 3);
    put(g, 9, {qs.x(), qs.y(), qs.z(), qs.w()});
    putVec(g, 10, am.V_BT, 6);
  }
  const auto& edges = s.graph.edges();
  const ActiveEstimate& e = s.estimate;
  const bool has_error = err.allFinite();
  put(b.engine, 0, {edges.empty() ? 0.0 : edges.front().tension_N, edges.empty() ? 0.0 : edges.back().tension_N});
  put(b.engine, 1, {e.valid ? 1.0 : 0.0});
  putVec(b.engine, 2, e.valid ? e.p_B : Eigen::Vector3d::Zero(), 3);
  putVec(b.engine, 3, e.valid ? e.eigenvalues_m2 : Eigen::Vector3d::Zero(), 3);
  put(b.engine, 4, {has_error ? 1.0 : 0.0});
  putVec(b.engine, 5, has_error ? err : Eigen::Vector3d::Zero(), 3);
  for (std::size_t k = 0; k < b.truth.size(); ++k) {
    const bool have = m.truth.valid && k < m.truth.contacts.size();
    const ContactTruth c = have ? m.truth.contacts[k] : ContactTruth{};
    put(b.truth[k], 0, {c.in_contact ? 1.0 : 0.0});
    put(b.truth[k], 1, {static_cast<double>(c.contact_ticks)});
    putVec(b.truth[k], 2, c.contact_mean_B, 3);
    putVec(b.truth[k], 3, c.contact_now_B, 3);
    putVec(b.truth[k], 4, c.surface_now_B, 3);
  }
  auto text = [&](std::vector<tick_block::TextChange>& list, const std::string& now) {
    if (b.ticks == 0 || list.back().text != now) list.push_back({b.ticks, now});
  };
  text(b.pipeline_state, s.pipeline_state);
  text(b.primitive, s.primitive);
  ++b.ticks;
  if (static_cast<long>(b.ticks) >= block_ticks_) flushBlock();
}

void RunLogWriter::flushBlock() {
  if (block_.ticks == 0) return;
  mcap_.write(ticks_channel_, block_t_ns_, tick_block::encode(block_));
  block_ = tick_block::emptyBlock(block_.truth.size());
}

void RunLogWriter::close() {
  if (mcap_.isOpen()) flushBlock();
  mcap_.close();
}

void RunLogWriter::writeFrames(const Snapshot& s, std::uint64_t t) {
  const auto it = ch_.find("/tf");
  if (it == ch_.end()) return;
  Json j;
  j.open().key("transforms").openArray();
  auto frame = [&](const char* child, const Eigen::Isometry3d& X) {
    j.open().key("timestamp");
    time(j, t);
    j.key("parent_frame_id").str("base").key("child_frame_id").str(child).key("translation");
    xyz(j, X.translation());
    j.key("rotation");
    quat(j, Eigen::Quaterniond(X.rotation()));
    j.close();
  };
  frame("tcp_right", s.measurement.right.X_BT);
  frame("tcp_left", s.measurement.left.X_BT);
  frame("sensor_right", s.measurement.right.X_BS);
  frame("sensor_left", s.measurement.left.X_BS);
  j.closeArray().close();
  mcap_.write(it->second, t, j.text());
}

void RunLogWriter::writeScene(const Snapshot& s, std::uint64_t t, bool with_cell) {
  const auto it = ch_.find("/scene");
  if (it == ch_.end()) return;
  Json j;
  j.open().key("deletions").openArray().closeArray().key("entities").openArray();
  // The table and the obstacles: once a second (an entity stays until it is
  // replaced), so a viewer that seeks finds them within a second.
  if (with_cell) cellEntity(j, meta_, t);
  graphEntities(j, s, t, max_tension_N_);
  j.closeArray().close();
  mcap_.write(it->second, t, j.text());
}

namespace {

void cellEntity(Json& j, const RunLogMeta& meta, std::uint64_t t) {
  entity(j, "cell", t);
  j.key("cubes").openArray();
  j.open().key("pose");
  scenePose(j, Eigen::Vector3d(0.45, 0.0, -0.005));
  j.key("size");
  xyz(j, Eigen::Vector3d(0.8, 1.0, 0.01));
  j.key("color");
  colour(j, 0.82, 0.8, 0.76, 1.0);
  j.close();
  for (const auto& o : meta.obstacles) {
    if (!o.fixture) continue;
    j.open().key("pose");
    scenePose(j, o.position_B);
    j.key("size");
    xyz(j, Eigen::Vector3d(0.03, 0.03, 0.03));
    j.key("color");
    colour(j, 0.45, 0.2, 0.6, 1.0);
    j.close();
  }
  j.closeArray().key("cylinders").openArray();
  for (const auto& o : meta.obstacles) {
    if (o.fixture) continue;
    j.open().key("pose");
    scenePose(j, o.position_B + Eigen::Vector3d(0, 0, 0.5 * o.height_m));
    j.key("size");
    xyz(j, Eigen::Vector3d(2 * o.radius_m, 2 * o.radius_m, o.height_m));
    j.key("bottom_scale").num(1).key("top_scale").num(1).key("color");
    colour(j, 0.55, 0.1, 0.1, 1.0);
    j.close();
  }
  j.closeArray();
  emptyLists(j, {"arrows", "spheres", "lines", "triangles", "texts", "models"});
  j.close();
}

void graphEntities(Json& j, const Snapshot& s, std::uint64_t t, double max_tension_N) {
  // The cable (simulation: the true one) and the graph's edges by tension.
  entity(j, "cable", t);
  j.key("lines").openArray();
  if (s.measurement.truth.valid && s.measurement.truth.cable_B.size() > 1) {
    j.open().key("type").integer(0).key("pose");
    scenePose(j, Eigen::Vector3d::Zero());
    j.key("thickness").num(0.004).key("scale_invariant").boolean(false).key("points").openArray();
    for (const auto& p : s.measurement.truth.cable_B) xyz(j, p, 4);  // 0.1 mm: a line 4 mm thick
    j.closeArray().key("color");
    colour(j, 0.15, 0.15, 0.15, 0.6);
    j.key("colors").openArray().closeArray().key("indices").openArray().closeArray().close();
  }
  const auto& pts = s.graph.points();
  for (const auto& e : s.graph.edges()) {
    const FeaturePoint* from = s.graph.find(e.from_id);
    const FeaturePoint* to = s.graph.find(e.to_id);
    if (from == nullptr || to == nullptr) continue;
    const double u = std::clamp(e.tension_N / max_tension_N, 0.0, 1.0);  // blue (slack) to red (the limit)
    j.open().key("type").integer(0).key("pose");
    scenePose(j, Eigen::Vector3d::Zero());
    j.key("thickness").num(0.002).key("scale_invariant").boolean(false).key("points").openArray();
    xyz(j, from->p_B);
    xyz(j, to->p_B);
    j.closeArray().key("color");
    colour(j, u, 0.2, 1.0 - u, 1.0);
    j.key("colors").openArray().closeArray().key("indices").openArray().closeArray().close();
  }
  j.closeArray();
  emptyLists(j, {"arrows", "cubes", "spheres", "cylinders", "triangles", "texts", "models"});
  j.close();
  // The feature points, their labels and covariance ellipsoids (3 sigma).
  entity(j, "points", t);
  j.key("spheres").openArray();
  for (const auto& p : pts) {
    j.open().key("pose");
    scenePose(j, p.p_B);
    j.key("size");
    xyz(j, Eigen::Vector3d::Constant(p.isContact() ? 0.008 : 0.012));
    j.key("color");
    classColour(j, p.cls);
    j.close();
    if (!p.isContact() || p.covariance_m2.isZero()) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(p.covariance_m2);
    if (es.info() != Eigen::Success) continue;
    Eigen::Matrix3d R = es.eigenvectors();
    if (R.determinant() < 0) R.col(0) = -R.col(0);
    const Eigen::Vector3d size = 6.0 * es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    j.open().key("pose");
    scenePose(j, p.p_B, Eigen::Quaterniond(R));
    j.key("size");
    xyz(j, size.cwiseMax(1e-4));
    j.key("color");
    classColour(j, p.cls, 0.3);
    j.close();
  }
  j.closeArray().key("texts").openArray();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = pts[i];
    char label[96];
    std::snprintf(label, sizeof label, "p%zu %s [%.1f %.1f %.1f] mm", i, std::string(toString(p.cls)).c_str(), 1e3 * p.p_B.x(),
                  1e3 * p.p_B.y(), 1e3 * p.p_B.z());
    j.open().key("pose");
    scenePose(j, p.p_B + Eigen::Vector3d(0, 0, 0.02));
    j.key("billboard").boolean(true).key("font_size").num(14).key("scale_invariant").boolean(true).key("color");
    colour(j, 0.05, 0.05, 0.05, 1.0);
    j.key("text").str(label).close();
  }
  j.closeArray();
  emptyLists(j, {"arrows", "cubes", "cylinders", "lines", "triangles", "models"});
  j.close();
}

}  // namespace

bool exportRunLogCsv(const std::string& mcap_file, const std::string& csv_base, std::string& error) {
  McapRunLog log;
  try {
    log = readMcapRunLog(mcap_file);
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  CsvRunLogWriter csv;
  if (!csv.open(csv_base, log.meta, error)) return false;
  for (const RunLogRow& r : log.rows) csv.writeRow(r);
  csv.close();
  error = log.complete ? "" : log.recovery;
  return true;
}

bool CsvRunLogWriter::open(const std::string& base, const RunLogMeta& meta, std::string& error) {
  if (csv_.is_open()) csv_.close();
  csv_.clear();
  csv_.open(base + ".csv");
  if (!csv_) {
    error = "cannot write " + base + ".csv";
    return false;
  }
  truth_count_ = meta.truth.size();
  csv_.precision(12);
  csv_ << "t_s";
  for (const char* arm : kArms) {
    for (const char* c : kWrench) csv_ << ",wrench_" << arm << "_" << c;
    for (const char* c : kPose) csv_ << ",tcp_" << arm << "_" << c;
  }
  csv_ << ",tension_R_N,tension_L_N,p_hat_x_m,p_hat_y_m,p_hat_z_m,lambda1_m2,lambda2_m2,lambda3_m2,"
          "err_x_mm,err_y_mm,err_z_mm,primitive,pipeline_state,events";
  // What replay needs beyond the columns above.
  for (const char* arm : kArms) {
    for (int j = 0; j < kJoints; ++j) csv_ << ",q_" << arm << "_" << j << "_rad";
    for (const char* c : kTwist) csv_ << ",twist_" << arm << "_" << c;
    for (const char* c : kPose) csv_ << ",sensor_" << arm << "_" << c;
    csv_ << ",wrench_" << arm << "_time_s,wrench_" << arm << "_seq";
  }
  csv_ << ",backend_status,backend_status_text,truth_valid";
  for (std::size_t k = 0; k < truth_count_; ++k) {
    for (const char* c : {"in_contact", "ticks", "x_m", "y_m", "z_m", "now_x_m", "now_y_m", "now_z_m"}) csv_ << ",truth" << k << "_" << c;
  }
  csv_ << "\n";

  YAML::Node n;
  n["format"] = "capstan-run-log 1";
  n["backend"] = meta.backend;
  n["control_rate_hz"] = meta.control_rate_hz;
  n["scenario"] = meta.scenario;
  n["scenario_file"] = meta.scenario_file;
  n["hw_config_file"] = meta.hw_config_file;
  n["seed"] = meta.seed;
  n["estimator"] = meta.estimator;
  n["motion"] = meta.motion;
  n["knowledge"] = meta.knowledge;
  n["expected_obstacles"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& e : meta.expected_obstacles) n["expected_obstacles"].push_back(e);
  n["truth"] = truthYaml(meta.truth);
  std::ofstream(base + ".meta.json") << toJson(n) << "\n";
  return true;
}

void CsvRunLogWriter::writeRow(const RunLogRow& r) {
  if (!csv_.is_open()) return;
  const Measurement& m = r.measurement;
  auto csvPose = [&](const Eigen::Isometry3d& X) {
    const Eigen::Quaterniond q(X.rotation());
    csv_ << ',' << X.translation().x() << ',' << X.translation().y() << ',' << X.translation().z() << ',' << q.w() << ','
         << q.x() << ',' << q.y() << ',' << q.z();
  };
  csv_ << m.t_s;
  for (const ArmMeasurement* a : {&m.right, &m.left}) {
    csv_ << ',' << a->wrench_S.force_N.x() << ',' << a->wrench_S.force_N.y() << ',' << a->wrench_S.force_N.z() << ','
         << a->wrench_S.torque_Nm.x() << ',' << a->wrench_S.torque_Nm.y() << ',' << a->wrench_S.torque_Nm.z();
    csvPose(a->X_BT);
  }
  csv_ << ',' << r.tension_R_N << ',' << r.tension_L_N;
  csv_ << ',' << r.p_hat_B.x() << ',' << r.p_hat_B.y() << ',' << r.p_hat_B.z() << ',' << r.eigenvalues_m2.x() << ','
       << r.eigenvalues_m2.y() << ',' << r.eigenvalues_m2.z() << ',' << r.error_mm.x() << ',' << r.error_mm.y() << ','
       << r.error_mm.z() << ',' << r.primitive << ',' << quoted(r.pipeline_state) << ',' << quoted(r.events);
  for (const ArmMeasurement* a : {&m.right, &m.left}) {
    for (int j = 0; j < kJoints; ++j) csv_ << ',' << (j < a->q_rad.size() ? a->q_rad[j] : 0.0);
    for (int j = 0; j < 6; ++j) csv_ << ',' << a->V_BT[j];
    csvPose(a->X_BS);
    csv_ << ',' << a->wrench_time_s << ',' << a->wrench_sequence;
  }
  csv_ << ',' << static_cast<int>(m.status) << ',' << quoted(m.status_text) << ',' << (m.truth.valid ? 1 : 0);
  for (std::size_t k = 0; k < truth_count_; ++k) {
    if (m.truth.valid && k < m.truth.contacts.size()) {
      const ContactTruth& t = m.truth.contacts[k];
      csv_ << ',' << (t.in_contact ? 1 : 0) << ',' << t.contact_ticks << ',' << t.contact_mean_B.x() << ','
           << t.contact_mean_B.y() << ',' << t.contact_mean_B.z() << ',' << t.contact_now_B.x() << ','
           << t.contact_now_B.y() << ',' << t.contact_now_B.z();
    } else {
      csv_ << ",0,0,0,0,0,0,0,0";
    }
  }
  csv_ << '\n';
}

}  // namespace capstan::engine
