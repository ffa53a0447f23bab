#include "engine/record/graph_writer.h"

#include "engine/io/json.h"

#include <cmath>

namespace capstan::engine {
namespace {
YAML::Node vec(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v[i]);
  return n;
}
}  // namespace

YAML::Node graphYaml(const DloGraph& graph) {
  YAML::Node root;
  YAML::Node pts(YAML::NodeType::Sequence);
  for (size_t i = 0; i < graph.points().size(); ++i) {
    const auto& p = graph.points()[i];
    YAML::Node n;
    n["index"] = static_cast<int>(i);
    n["id"] = p.id;
    n["class"] = std::string(toString(p.cls));
    if (p.cls == FeatureClass::kGripper) n["arm"] = p.arm == Arm::kRight ? "right" : "left";
    n["p_m"] = vec(p.p_B);
    YAML::Node q(YAML::NodeType::Sequence);
    q.push_back(p.Q_B.w()); q.push_back(p.Q_B.x()); q.push_back(p.Q_B.y()); q.push_back(p.Q_B.z());
    n["q_wxyz"] = q;
    n["mass_kg"] = p.mass_kg;
    if (p.cls == FeatureClass::kBilateral) {
      n["j"] = p.bilateral_index;
      n["constraint"] = p.constraint_id;
      n["thickness_m"] = p.thickness_m;
      n["width_m"] = p.width_m;
    }
    if (p.isContact()) {
      n["surface_m"] = vec(p.surface_B);  // the contacted surface under the DLO (p_m: its centre line)
      YAML::Node cov(YAML::NodeType::Sequence);
      for (int r = 0; r < 3; ++r) for (int c = 0; c < 3; ++c) cov.push_back(p.covariance_m2(r, c));
      n["covariance_m2"] = cov;
      n["converged"] = p.converged;
      n["held"] = p.held;
      n["fixed"] = p.fixed;
    }
    n["linked"] = p.linked;
    pts.push_back(n);
  }
  root["points"] = pts;
  YAML::Node eds(YAML::NodeType::Sequence);
  for (const auto& e : graph.edges()) {
    YAML::Node n;
    n["from"] = e.from_id;
    n["to"] = e.to_id;
    n["length_m"] = e.length_m;
    n["sag_m"] = std::isfinite(e.sag_m) ? e.sag_m : -1.0;
    n["tension_N"] = e.tension_N;
    n["elasticity_N_per_m"] = e.elasticity_N_per_m;
    n["increase_tension"] = e.increase_tension;
    eds.push_back(n);
  }
  root["edges"] = eds;
  root["capstan_ratio"] = graph.capstanRatio();
  return root;
}

std::string graphYamlString(const DloGraph& graph) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << graphYaml(graph);
  return out.c_str();
}

std::string graphJsonString(const DloGraph& graph) { return toJson(graphYaml(graph)); }

}  // namespace capstan::engine
