#include "engine/io/run_log.h"

#include "engine/io/config_error.h"
#include "engine/io/json.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <cstdlib>
#include <map>
#include <sstream>

namespace capstan::engine {

namespace run_log_columns {
const char* const kArms[2] = {"R", "L"};
const char* const kWrench[6] = {"fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm"};
const char* const kPose[7] = {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"};
const char* const kTwist[6] = {"vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s"};

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? '\'' : c;
  return q + "\"";
}
}  // namespace run_log_columns

namespace {

using namespace run_log_columns;

// One CSV line split at commas outside double quotes.
std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool in_quotes = false;
  for (char c : line) {
    if (c == '"') {
      in_quotes = !in_quotes;
    } else if (c == ',' && !in_quotes) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

}  // namespace

RecordedRun loadRunLog(const std::string& file) {
  RecordedRun run;
  run.file = file;
  if (file.size() > 5 && file.substr(file.size() - 5) == ".mcap") {
    McapRunLog log = readMcapRunLog(file);
    run.meta = std::move(log.meta);
    run.complete = log.complete;
    run.recovery = log.recovery;
    run.ticks.reserve(log.rows.size());
    for (auto& r : log.rows) run.ticks.push_back(std::move(r.measurement));
    return run;
  }
  requireReadableFile(file);
  std::ifstream in(file);
  if (!in) throw ConfigError(file, "", "cannot open the log");
  // The meta data beside it.
  std::string meta_file = file;
  if (meta_file.size() > 4 && meta_file.substr(meta_file.size() - 4) == ".csv") meta_file.resize(meta_file.size() - 4);
  meta_file += ".meta.json";
  YAML::Node meta;
  try {
    meta = YAML::LoadFile(meta_file);
  } catch (const std::exception& e) {
    throw ConfigError(meta_file, "", std::string("cannot read the log's meta data: ") + e.what());
  }
  auto metaField = [&](const char* key) {
    if (!meta[key]) throw ConfigError(meta_file, key, "missing");
    return meta[key];
  };
  try {
    if (metaField("format").as<std::string>() != "capstan-run-log 1") {
      throw ConfigError(meta_file, "format", "'" + meta["format"].as<std::string>() + "' is not capstan-run-log 1");
    }
    run.meta.backend = metaField("backend").as<std::string>();
    run.meta.control_rate_hz = metaField("control_rate_hz").as<double>();
    run.meta.scenario = metaField("scenario").as<std::string>();
    run.meta.scenario_file = metaField("scenario_file").as<std::string>();
    run.meta.hw_config_file = metaField("hw_config_file").as<std::string>();
    run.meta.seed = metaField("seed").as<unsigned>();
    if (meta["estimator"]) run.meta.estimator = meta["estimator"].as<std::string>();
    if (meta["motion"]) run.meta.motion = meta["motion"].as<std::string>();
    if (meta["knowledge"]) run.meta.knowledge = meta["knowledge"].as<std::string>();
    for (const auto& e : metaField("expected_obstacles")) run.meta.expected_obstacles.push_back(e.as<std::string>());
    for (const auto& t : metaField("truth")) {
      ContactTruth ct;
      ct.obstacle = t["obstacle"].as<std::string>();
      ct.element = t["element"].as<std::string>();
      const std::string cls = t["class"].as<std::string>();
      ct.cls = cls == "U" ? FeatureClass::kUnilateral
               : cls == "B" ? FeatureClass::kBilateral
               : cls == "F" ? FeatureClass::kFullyConstrained
                            : throw ConfigError(meta_file, "truth.class", "'" + cls + "' is not U, B or F");
      ct.bilateral_index = t["bilateral_index"].as<int>();
      ct.surface_radius_m = t["surface_radius_m"].as<double>();
      for (int k = 0; k < 3; ++k) ct.surface_axis_point_B[k] = t["surface_axis_point_m"][k].as<double>();
      run.meta.truth.push_back(ct);
    }
  } catch (const YAML::Exception& e) {
    throw ConfigError(meta_file, "", std::string("malformed meta data: ") + e.what());
  }
  if (!(run.meta.control_rate_hz > 0)) throw ConfigError(meta_file, "control_rate_hz", "must be > 0");

  std::string line;
  if (!std::getline(in, line)) throw ConfigError(file, "", "empty log");
  const std::vector<std::string> header = splitCsv(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  auto need = [&](const std::string& name) {
    const auto it = col.find(name);
    if (it == col.end()) throw ConfigError(file, name, "missing column (is this a Capstan run log?)");
    return it->second;
  };
  // Resolve every column once.
  struct ArmCols {
    std::size_t wrench[6], tcp[7], q[kJoints], twist[6], sensor[7], time, seq;
  } arms[2];
  for (int a = 0; a < 2; ++a) {
    const std::string arm = kArms[a];
    for (int k = 0; k < 6; ++k) arms[a].wrench[k] = need("wrench_" + arm + "_" + kWrench[k]);
    for (int k = 0; k < 7; ++k) arms[a].tcp[k] = need("tcp_" + arm + "_" + kPose[k]);
    for (int k = 0; k < kJoints; ++k) arms[a].q[k] = need("q_" + arm + "_" + std::to_string(k) + "_rad");
    for (int k = 0; k < 6; ++k) arms[a].twist[k] = need("twist_" + arm + "_" + kTwist[k]);
    for (int k = 0; k < 7; ++k) arms[a].sensor[k] = need("sensor_" + arm + "_" + kPose[k]);
    arms[a].time = need("wrench_" + arm + "_time_s");
    arms[a].seq = need("wrench_" + arm + "_seq");
  }
  const std::size_t c_t = need("t_s"), c_status = need("backend_status"), c_status_text = need("backend_status_text"),
                    c_truth = need("truth_valid");
  std::vector<std::array<std::size_t, 8>> truth_cols;
  for (std::size_t k = 0; k < run.meta.truth.size(); ++k) {
    std::array<std::size_t, 8> c{};
    int i = 0;
    for (const char* n : {"in_contact", "ticks", "x_m", "y_m", "z_m", "now_x_m", "now_y_m", "now_z_m"}) {
      c[i++] = need("truth" + std::to_string(k) + "_" + n);
    }
    truth_cols.push_back(c);
  }

  long line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() != header.size()) {
      throw ConfigError(file, "line " + std::to_string(line_no),
                        std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()));
    }
    auto num = [&](std::size_t c) {
      const std::string& v = cells[c];
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0') {
        throw ConfigError(file, "line " + std::to_string(line_no) + ", column " + header[c], "'" + v + "' is not a number");
      }
      return d;
    };
    auto isoOf = [&](const std::size_t* c) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = Eigen::Vector3d(num(c[0]), num(c[1]), num(c[2]));
      Eigen::Quaterniond q(num(c[3]), num(c[4]), num(c[5]), num(c[6]));
      X.linear() = q.normalized().toRotationMatrix();
      return X;
    };
    Measurement m;
    m.t_s = num(c_t);
    for (int a = 0; a < 2; ++a) {
      ArmMeasurement& am = a == 0 ? m.right : m.left;
      const ArmCols& c = arms[a];
      am.wrench_S.force_N = Eigen::Vector3d(num(c.wrench[0]), num(c.wrench[1]), num(c.wrench[2]));
      am.wrench_S.torque_Nm = Eigen::Vector3d(num(c.wrench[3]), num(c.wrench[4]), num(c.wrench[5]));
      am.X_BT = isoOf(c.tcp);
      am.X_BS = isoOf(c.sensor);
      am.q_rad.resize(kJoints);
      for (int k = 0; k < kJoints; ++k) am.q_rad[k] = num(c.q[k]);
      for (int k = 0; k < 6; ++k) am.V_BT[k] = num(c.twist[k]);
      am.wrench_time_s = num(c.time);
      am.wrench_sequence = static_cast<long>(num(c.seq));
      const Measurement* prev = run.ticks.empty() ? nullptr : &run.ticks.back();
      const ArmMeasurement* pa = prev ? (a == 0 ? &prev->right : &prev->left) : nullptr;
      const double dt = prev ? m.t_s - prev->t_s : 0.0;
      am.qdot_rad_s = pa && dt > 0 ? ((am.q_rad - pa->q_rad) / dt).eval() : Eigen::VectorXd::Zero(kJoints).eval();
    }
    const double st = num(c_status);
    if (st != 0 && st != 1 && st != 2 && st != 3) {
      throw ConfigError(file, "line " + std::to_string(line_no) + ", column backend_status",
                        "'" + cells[c_status] + "' is not a backend status (0..3)");
    }
    m.status = static_cast<BackendStatus>(static_cast<int>(st));
    m.status_text = cells[c_status_text];
    m.truth.valid = num(c_truth) != 0.0;
    if (m.truth.valid) {
      m.truth.contacts = run.meta.truth;
      for (std::size_t k = 0; k < truth_cols.size(); ++k) {
        ContactTruth& t = m.truth.contacts[k];
        t.in_contact = num(truth_cols[k][0]) != 0.0;
        t.contact_ticks = static_cast<long>(num(truth_cols[k][1]));
        t.contact_mean_B = Eigen::Vector3d(num(truth_cols[k][2]), num(truth_cols[k][3]), num(truth_cols[k][4]));
        t.contact_now_B = Eigen::Vector3d(num(truth_cols[k][5]), num(truth_cols[k][6]), num(truth_cols[k][7]));
      }
    }
    run.ticks.push_back(std::move(m));
  }
  if (run.ticks.empty()) throw ConfigError(file, "", "no rows after the header");
  return run;
}

}  // namespace capstan::engine
