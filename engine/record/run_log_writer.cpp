#include "engine/record/run_log_writer.h"

#include "engine/io/json.h"

#include <yaml-cpp/yaml.h>

namespace capstan::engine {
namespace {

using namespace run_log_columns;

void pose(std::ostream& o, const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  o << ',' << X.translation().x() << ',' << X.translation().y() << ',' << X.translation().z() << ',' << q.w() << ','
    << q.x() << ',' << q.y() << ',' << q.z();
}

std::string className(FeatureClass c) { return std::string(toString(c)); }

}  // namespace

bool RunLogWriter::open(const std::string& base, const RunLogMeta& meta, std::string& error) {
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
  n["truth"] = YAML::Node(YAML::NodeType::Sequence);
  for (const ContactTruth& t : meta.truth) {
    YAML::Node tn;
    tn["obstacle"] = t.obstacle;
    tn["element"] = t.element;
    tn["class"] = className(t.cls);
    tn["bilateral_index"] = t.bilateral_index;
    tn["surface_radius_m"] = t.surface_radius_m;
    for (int k = 0; k < 3; ++k) tn["surface_axis_point_m"].push_back(t.surface_axis_point_B[k]);
    n["truth"].push_back(tn);
  }
  std::ofstream(base + ".meta.json") << toJson(n) << "\n";
  return true;
}

void RunLogWriter::write(const Snapshot& s, const Eigen::Vector3d& err) {
  if (!csv_.is_open()) return;
  std::string events;
  for (const auto& e : s.events) events += (events.empty() ? "" : "; ") + std::string(toString(e.kind));
  const auto& edges = s.graph.edges();
  const Measurement& m = s.measurement;
  csv_ << s.t_s;
  for (const ArmMeasurement* a : {&m.right, &m.left}) {
    csv_ << ',' << a->wrench_S.force_N.x() << ',' << a->wrench_S.force_N.y() << ',' << a->wrench_S.force_N.z() << ','
         << a->wrench_S.torque_Nm.x() << ',' << a->wrench_S.torque_Nm.y() << ',' << a->wrench_S.torque_Nm.z();
    pose(csv_, a->X_BT);
  }
  csv_ << ',' << (edges.empty() ? 0.0 : edges.front().tension_N) << ',' << (edges.empty() ? 0.0 : edges.back().tension_N);
  const Eigen::Vector3d p = s.estimate.valid ? s.estimate.p_B : Eigen::Vector3d::Zero();
  const Eigen::Vector3d lam = s.estimate.valid ? s.estimate.eigenvalues_m2 : Eigen::Vector3d::Zero();
  csv_ << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << lam.x() << ',' << lam.y() << ',' << lam.z() << ','
       << err.x() << ',' << err.y() << ',' << err.z() << ',' << s.primitive << ',' << quoted(s.pipeline_state) << ','
       << quoted(events);
  for (const ArmMeasurement* a : {&m.right, &m.left}) {
    for (int j = 0; j < kJoints; ++j) csv_ << ',' << (j < a->q_rad.size() ? a->q_rad[j] : 0.0);
    for (int j = 0; j < 6; ++j) csv_ << ',' << a->V_BT[j];
    pose(csv_, a->X_BS);
    csv_ << ',' << a->wrench_time_s << ',' << a->wrench_sequence;
  }
  csv_ << ',' << static_cast<int>(m.status) << ',' << quoted(m.status_text) << ',' << (m.truth.valid ? 1 : 0);
  for (std::size_t k = 0; k < truth_count_; ++k) {
    if (k < m.truth.contacts.size()) {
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
