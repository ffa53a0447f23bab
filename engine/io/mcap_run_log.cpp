// readMcapRunLog: the MCAP run log (engine/record/run_log_writer.h) read
// back, its channels joined by log time into one row per tick.
#include "engine/io/config_error.h"
#include "engine/io/json_value.h"
#include "engine/io/mcap.h"
#include "engine/io/run_log.h"
#include "engine/io/tick_block.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

namespace capstan::engine {
namespace {

// Reading one message's fields; a missing or mistyped one is an error
// naming the topic, the tick and the field.
struct Msg {
  const JsonValue& v;
  const std::string& topic;
  double t;
  [[noreturn]] void fail(const char* field, const std::string& what) const {
    throw std::invalid_argument(topic + " at t = " + std::to_string(t) + " s: field '" + field + "' " + what);
  }
  const JsonValue& at(const char* field) const {
    const JsonValue* f = v.get(field);
    if (f == nullptr) fail(field, "is missing");
    return *f;
  }
  double num(const char* field) const {
    try {
      return at(field).number();
    } catch (const std::invalid_argument& e) {
      fail(field, e.what());
    }
  }
  bool flag(const char* field) const {
    try {
      return at(field).boolean();
    } catch (const std::invalid_argument& e) {
      fail(field, e.what());
    }
  }
  std::string text(const char* field) const {
    try {
      return at(field).string();
    } catch (const std::invalid_argument& e) {
      fail(field, e.what());
    }
  }
  Eigen::VectorXd vec(const JsonValue& a, const char* field, int n) const {
    if (a.type() != JsonValue::Type::kArray || (n >= 0 && static_cast<int>(a.items().size()) != n)) {
      fail(field, n >= 0 ? "is not an array of " + std::to_string(n) + " numbers" : "is not an array");
    }
    Eigen::VectorXd out(static_cast<Eigen::Index>(a.items().size()));
    for (std::size_t i = 0; i < a.items().size(); ++i) {
      try {
        out[static_cast<Eigen::Index>(i)] = a.items()[i].number();
      } catch (const std::invalid_argument& e) {
        fail(field, e.what());
      }
    }
    return out;
  }
  Eigen::VectorXd vec(const char* field, int n = -1) const { return vec(at(field), field, n); }
  Eigen::Isometry3d pose(const char* field) const {
    const Msg p{at(field), topic, t};
    const Eigen::Vector3d x = p.vec("position", 3);
    const Eigen::VectorXd q = p.vec("orientation", 4);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = x;
    X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    return X;
  }
};

bool isFormat3(const mcap::File& f) {
  for (const auto& m : f.metadata) {
    if (m.name == "capstan") {
      const auto it = m.values.find("format");
      return it != m.values.end() && it->second == "capstan-run-log 3";
    }
  }
  return false;
}

void readMeta(const mcap::File& f, const std::string& file, RunLogMeta& meta) {
  const mcap::Metadata* md = nullptr;
  for (const auto& m : f.metadata) {
    if (m.name == "capstan") md = &m;
  }
  if (md == nullptr) throw ConfigError(file, "metadata", "no 'capstan' metadata record (is this a Capstan run log?)");
  auto get = [&](const char* key) -> std::string {
    const auto it = md->values.find(key);
    if (it == md->values.end()) throw ConfigError(file, std::string("metadata.") + key, "missing");
    return it->second;
  };
  const std::string format = get("format");
  if (format != "capstan-run-log 2" && format != "capstan-run-log 3") {
    throw ConfigError(file, "metadata.format", "'" + format + "' is not capstan-run-log 2 or 3");
  }
  try {
    meta.backend = get("backend");
    meta.control_rate_hz = std::stod(get("control_rate_hz"));
    meta.scenario = get("scenario");
    meta.scenario_file = get("scenario_file");
    meta.hw_config_file = get("hw_config_file");
    meta.seed = static_cast<unsigned>(std::stoul(get("seed")));
    meta.estimator = get("estimator");
    meta.motion = get("motion");
    meta.knowledge = get("knowledge");
    meta.version = get("version");
    meta.params_yaml = get("params");
    for (const auto& e : YAML::Load(get("expected_obstacles"))) meta.expected_obstacles.push_back(e.as<std::string>());
    for (const auto& tn : YAML::Load(get("truth"))) {
      ContactTruth ct;
      ct.obstacle = tn["obstacle"].as<std::string>();
      ct.element = tn["element"].as<std::string>();
      const std::string cls = tn["class"].as<std::string>();
      ct.cls = cls == "B" ? FeatureClass::kBilateral : cls == "F" ? FeatureClass::kFullyConstrained : FeatureClass::kUnilateral;
      ct.bilateral_index = tn["bilateral_index"].as<int>();
      ct.surface_radius_m = tn["surface_radius_m"].as<double>();
      for (int k = 0; k < 3; ++k) ct.surface_axis_point_B[k] = tn["surface_axis_point_m"][k].as<double>();
      meta.truth.push_back(ct);
    }
    for (const auto& on : YAML::Load(get("obstacles"))) {
      RunLogMeta::SceneObstacle o;
      o.name = on["name"].as<std::string>();
      o.fixture = on["fixture"].as<bool>();
      for (int k = 0; k < 3; ++k) o.position_B[k] = on["position_m"][k].as<double>();
      o.radius_m = on["radius_m"].as<double>();
      o.height_m = on["height_m"].as<double>();
      meta.obstacles.push_back(o);
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(file, "metadata", std::string("malformed: ") + e.what());
  }
  if (!(meta.control_rate_hz > 0)) throw ConfigError(file, "metadata.control_rate_hz", "must be > 0");
}

// Tick t's three components of a series of width 3 (tick-major).
Eigen::Vector3d at3(const std::vector<double>& v, std::size_t t) { return Eigen::Map<const Eigen::Vector3d>(v.data() + 3 * t); }

// Format 3: every tick from the /ticks blocks; the backend's status and the
// events, which the blocks do not carry, from their channels by time.
void readTickBlocks(const mcap::File& f, const std::string& file, McapRunLog& log) {
  using namespace tick_block;
  const std::size_t truth_n = log.meta.truth.size();
  // By log time [ns], which is the tick's (RunLogWriter writes them at it).
  std::vector<std::pair<std::uint64_t, std::pair<BackendStatus, std::string>>> statuses;
  std::vector<std::pair<std::uint64_t, std::string>> events;
  for (const mcap::Message& m : f.messages) {
    const std::string& topic = f.channels.at(m.channel_id).topic;
    const double t_msg = static_cast<double>(m.log_time_ns) * 1e-9;
    try {
      if (topic == "/ticks") {
        const Block b = decode(m.data);
        if (b.first_tick != log.rows.size()) {
          throw std::invalid_argument("a block starting at tick " + std::to_string(b.first_tick) + " after " +
                                      std::to_string(log.rows.size()) + " ticks");
        }
        if (b.truth.size() != truth_n) {
          throw std::invalid_argument("a block with " + std::to_string(b.truth.size()) + " truth elements, the metadata " +
                                      std::to_string(truth_n));
        }
        std::size_t state_i = 0, prim_i = 0;
        std::string state, primitive;
        for (std::uint32_t t = 0; t < b.ticks; ++t) {
          RunLogRow r;
          Measurement& me = r.measurement;
          me.t_s = b.top.values[0][t];
          const Group* groups[2] = {&b.right, &b.left};
          ArmMeasurement* arms[2] = {&me.right, &me.left};
          for (int a = 0; a < 2; ++a) {
            const auto& v = groups[a]->values;
            ArmMeasurement& am = *arms[a];
            auto vec = [&](std::size_t s) {
              const std::size_t w = v[s].size() / b.ticks;
              return Eigen::Map<const Eigen::VectorXd>(v[s].data() + t * w, static_cast<Eigen::Index>(w));
            };
            auto pose = [&](std::size_t sp, std::size_t sq) {
              Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
              X.translation() = vec(sp);
              const auto q = vec(sq);
              X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
              return X;
            };
            am.wrench_time_s = v[0][t];
            am.wrench_sequence = std::lround(v[1][t]);
            am.wrench_S.force_N = vec(2);
            am.wrench_S.torque_Nm = vec(3);
            am.q_rad = vec(4);
            am.qdot_rad_s = vec(5);
            am.X_BT = pose(6, 7);
            am.X_BS = am.X_BT * pose(8, 9);
            am.V_BT = vec(10);
          }
          const auto& e = b.engine.values;
          r.tension_R_N = e[0][2 * t];
          r.tension_L_N = e[0][2 * t + 1];
          r.p_hat_B = at3(e[2], t);
          r.eigenvalues_m2 = at3(e[3], t);
          if (e[4][t] != 0.0) r.error_mm = at3(e[5], t);
          me.truth.valid = b.top.values[1][t] != 0.0;
          if (me.truth.valid) {
            me.truth.contacts = log.meta.truth;
            for (std::size_t k = 0; k < truth_n; ++k) {
              const auto& tv = b.truth[k].values;
              ContactTruth& c = me.truth.contacts[k];
              c.in_contact = tv[0][t] != 0.0;
              c.contact_ticks = std::lround(tv[1][t]);
              c.contact_mean_B = at3(tv[2], t);
              c.contact_now_B = at3(tv[3], t);
              c.surface_now_B = at3(tv[4], t);
            }
            me.truth.cable_tension_right_N = b.top.values[2][2 * t];
            me.truth.cable_tension_left_N = b.top.values[2][2 * t + 1];
          }
          while (state_i < b.pipeline_state.size() && b.pipeline_state[state_i].tick <= t) state = b.pipeline_state[state_i++].text;
          while (prim_i < b.primitive.size() && b.primitive[prim_i].tick <= t) primitive = b.primitive[prim_i++].text;
          r.pipeline_state = state;
          r.primitive = primitive;
          log.rows.push_back(std::move(r));
        }
      } else if (topic == "/backend/status" || topic == "/events") {
        const JsonValue v = JsonValue::parse(m.data);
        const Msg g{v, topic, t_msg};
        if (topic == "/events") {
          events.push_back({m.log_time_ns, g.text("kind")});
        } else {
          const double st = g.num("status");
          if (st != 0 && st != 1 && st != 2 && st != 3) g.fail("status", "is not a backend status (0..3)");
          statuses.push_back({m.log_time_ns, {static_cast<BackendStatus>(static_cast<int>(st)), g.text("text")}});
        }
      }
    } catch (const std::invalid_argument& e) {
      throw ConfigError(file, topic, "message at t = " + std::to_string(t_msg) + " s: " + e.what());
    }
  }
  // Each tick's status is the last one said at or before it; each event goes
  // to the tick at its time.
  std::size_t si = 0, ei = 0;
  BackendStatus status = BackendStatus::kOk;
  std::string status_text;
  for (RunLogRow& r : log.rows) {
    const std::uint64_t t = r.measurement.t_s <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(r.measurement.t_s * 1e9));
    while (si < statuses.size() && statuses[si].first <= t) {
      status = statuses[si].second.first;
      status_text = statuses[si].second.second;
      ++si;
    }
    r.measurement.status = status;
    r.measurement.status_text = status_text;
    while (ei < events.size() && events[ei].first <= t) {
      r.events += (r.events.empty() ? "" : "; ") + events[ei++].second;
    }
  }
}

}  // namespace

McapRunLog readMcapRunLog(const std::string& file) {
  const mcap::File f = mcap::readFile(file);
  McapRunLog log;
  log.complete = f.complete;
  log.recovery = f.recovery;
  readMeta(f, file, log.meta);
  if (f.metadata.size() > 0 && isFormat3(f)) {
    readTickBlocks(f, file, log);
    if (log.rows.empty()) throw ConfigError(file, "", "no whole tick in the log" + (f.complete ? "" : " (" + f.recovery + ")"));
    return log;
  }
  // Each message to its tick's row: a new row when the log time moves on.
  std::uint64_t row_time = 0;
  bool have_row = false;
  BackendStatus status = BackendStatus::kOk;
  std::string status_text;
  std::vector<bool> has_wrench;  // per row: both wrenches seen (a whole tick)
  for (const mcap::Message& m : f.messages) {
    const std::string& topic = f.channels.at(m.channel_id).topic;
    if (topic == "/graph" || topic == "/scene" || topic == "/tf" || topic == "/log") continue;
    // A tick's messages share its log time: a later time opens the next row.
    if (!have_row || m.log_time_ns > row_time) {
      log.rows.emplace_back();
      has_wrench.push_back(false);
      row_time = m.log_time_ns;
      have_row = true;
      log.rows.back().measurement.status = status;
      log.rows.back().measurement.status_text = status_text;
    }
    RunLogRow& r = log.rows.back();
    Measurement& me = r.measurement;
    try {
      const JsonValue v = JsonValue::parse(m.data);
      const Msg g{v, topic, static_cast<double>(m.log_time_ns) * 1e-9};
      if (topic == "/wrist/right/wrench" || topic == "/wrist/left/wrench") {
        ArmMeasurement& a = topic == "/wrist/right/wrench" ? me.right : me.left;
        me.t_s = g.num("t");
        const Msg raw{g.at("raw"), topic, g.t};
        a.wrench_S.force_N = raw.vec("force", 3);
        a.wrench_S.torque_Nm = raw.vec("torque", 3);
        a.wrench_time_s = g.num("sample_time");
        a.wrench_sequence = static_cast<long>(g.num("sequence"));
        if (topic == "/wrist/left/wrench") has_wrench.back() = true;
      } else if (topic == "/arm/right/joints" || topic == "/arm/left/joints") {
        ArmMeasurement& a = topic == "/arm/right/joints" ? me.right : me.left;
        a.q_rad = g.vec("position");
        a.qdot_rad_s = g.vec("velocity");
      } else if (topic == "/arm/right/poses" || topic == "/arm/left/poses") {
        ArmMeasurement& a = topic == "/arm/right/poses" ? me.right : me.left;
        a.X_BT = g.pose("tcp");
        a.X_BS = g.pose("sensor");
        a.V_BT = g.vec("twist", 6);
      } else if (topic == "/estimate") {
        r.p_hat_B = g.flag("valid") ? Eigen::Vector3d(g.vec("p", 3)) : Eigen::Vector3d::Zero();
        r.eigenvalues_m2 = g.flag("valid") ? Eigen::Vector3d(g.vec("eigenvalues", 3)) : Eigen::Vector3d::Zero();
        r.error_mm = g.vec("error_mm", 3);
      } else if (topic == "/pipeline") {
        r.pipeline_state = g.text("state");
        r.primitive = g.text("primitive");
        r.tension_R_N = g.num("tension_right");
        r.tension_L_N = g.num("tension_left");
      } else if (topic == "/backend/status") {
        const double st = g.num("status");
        if (st != 0 && st != 1 && st != 2 && st != 3) g.fail("status", "is not a backend status (0..3)");
        status = static_cast<BackendStatus>(static_cast<int>(st));
        status_text = g.text("text");
        me.status = status;
        me.status_text = status_text;
      } else if (topic == "/events") {
        r.events += (r.events.empty() ? "" : "; ") + g.text("kind");
      } else if (topic == "/truth") {
        const JsonValue& cs = g.at("contacts");
        if (cs.items().size() != log.meta.truth.size()) {
          g.fail("contacts", "has " + std::to_string(cs.items().size()) + " elements, the metadata " +
                                 std::to_string(log.meta.truth.size()));
        }
        me.truth.valid = g.flag("valid");
        me.truth.contacts = log.meta.truth;
        for (std::size_t k = 0; k < cs.items().size(); ++k) {
          const Msg c{cs.items()[k], topic, g.t};
          ContactTruth& t = me.truth.contacts[k];
          t.in_contact = c.flag("in_contact");
          t.contact_ticks = static_cast<long>(c.num("ticks"));
          t.contact_mean_B = c.vec("mean", 3);
          t.contact_now_B = c.vec("now", 3);
          t.surface_now_B = c.vec("surface_now", 3);
        }
        me.truth.cable_tension_right_N = g.num("tension_right");
        me.truth.cable_tension_left_N = g.num("tension_left");
      }
    } catch (const std::invalid_argument& e) {
      throw ConfigError(file, topic, e.what());
    }
  }
  // A tick cut off before its last wrench (the end of a truncated file) is dropped.
  while (!log.rows.empty() && (!has_wrench.back() || log.rows.back().measurement.right.q_rad.size() == 0 ||
                               log.rows.back().measurement.left.q_rad.size() == 0)) {
    log.rows.pop_back();
    has_wrench.pop_back();
  }
  if (log.rows.empty()) throw ConfigError(file, "", "no whole tick in the log" + (f.complete ? "" : " (" + f.recovery + ")"));
  return log;
}

}  // namespace capstan::engine
