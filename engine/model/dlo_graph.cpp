#include "engine/model/dlo_graph.h"

#include "engine/model/frames.h"

#include <algorithm>
#include <cmath>

namespace capstan::engine {

DloGraph::DloGraph(ModelParams params) : params_(params) {}

DloGraph DloGraph::betweenGrippers(const ModelParams& params, const Eigen::Vector3d& p_R_B,
                                   const Eigen::Quaterniond& Q_R_B, const Eigen::Vector3d& p_L_B,
                                   const Eigen::Quaterniond& Q_L_B) {
  DloGraph g(params);
  FeaturePoint r;
  r.cls = FeatureClass::kGripper;
  r.arm = Arm::kRight;
  r.p_B = p_R_B;
  r.Q_B = Q_R_B;
  FeaturePoint l = r;
  l.arm = Arm::kLeft;
  l.p_B = p_L_B;
  l.Q_B = Q_L_B;
  g.append(r);
  g.append(l);
  return g;
}

int DloGraph::addId() { return next_id_++; }

int DloGraph::append(FeaturePoint point) {
  point.id = addId();
  points_.push_back(point);
  rebuildEdges();
  return point.id;
}

int DloGraph::prepend(FeaturePoint point) {
  point.id = addId();
  points_.insert(points_.begin(), point);
  rebuildEdges();
  return point.id;
}

std::optional<int> DloGraph::insertBetween(int lower_id, int upper_id, FeaturePoint point) {
  const int a = indexOf(lower_id);
  const int b = indexOf(upper_id);
  if (a < 0 || b < 0 || b != a + 1) return std::nullopt;
  point.id = addId();
  points_.insert(points_.begin() + b, point);
  rebuildEdges();
  return point.id;
}

std::optional<int> DloGraph::insertAlong(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, FeaturePoint point) {
  const std::vector<int> path = pathIndices();
  if (path.size() < 2) return std::nullopt;
  const double s = (point.p_B - origin).dot(u);
  std::size_t k = 1;  // before path[k]
  while (k + 1 < path.size() && (points_[path[k]].p_B - origin).dot(u) < s) ++k;
  return insertBetween(points_[path[k - 1]].id, points_[path[k]].id, std::move(point));
}

bool DloGraph::remove(int id) {
  const int i = indexOf(id);
  if (i < 0) return false;
  points_.erase(points_.begin() + i);
  rebuildEdges();
  return true;
}

std::vector<int> DloGraph::pathIndices() const {
  std::vector<int> path;
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    if (points_[i].linked) path.push_back(i);
  }
  return path;
}

const FeaturePoint* DloGraph::find(int id) const {
  const int i = indexOf(id);
  return i < 0 ? nullptr : &points_[i];
}

FeaturePoint* DloGraph::find(int id) {
  const int i = indexOf(id);
  return i < 0 ? nullptr : &points_[i];
}

int DloGraph::indexOf(int id) const {
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    if (points_[i].id == id) return i;
  }
  return -1;
}

const FeaturePoint* DloGraph::gripper(Arm arm) const {
  for (const auto& p : points_) {
    if (p.cls == FeatureClass::kGripper && p.arm == arm) return &p;
  }
  return nullptr;
}

Eigen::Vector3d DloGraph::hangingPull(Arm arm) const {
  const auto linked = [](const FeaturePoint& p) { return p.linked; };
  const auto first = std::find_if(points_.begin(), points_.end(), linked);
  const auto last = std::find_if(points_.rbegin(), points_.rend(), linked);
  for (const FeaturePoint* end : {first == points_.end() ? nullptr : &*first,
                                  last == points_.rend() ? nullptr : &*last}) {
    if (end && end->cls == FeatureClass::kGripper && end->arm == arm) {
      return Eigen::Vector3d(0.0, 0.0, -params_.gravity_m_per_s2 * end->hanging_mass_kg);
    }
  }
  return Eigen::Vector3d::Zero();
}

void DloGraph::setGripperPose(Arm arm, const Eigen::Vector3d& p_B, const Eigen::Quaterniond& Q_B) {
  for (auto& p : points_) {
    if (p.cls == FeatureClass::kGripper && p.arm == arm) {
      p.p_B = p_B;
      p.Q_B = Q_B;
    }
  }
}

void DloGraph::linkBilateral(int active_id, int previous_id) {
  const FeaturePoint* active = find(active_id);
  if (active == nullptr || active->cls != FeatureClass::kBilateral) return;
  const int hook = active->constraint_id;
  for (auto& p : points_) {
    if (p.cls != FeatureClass::kBilateral || p.constraint_id != hook) continue;
    p.linked = p.id == active_id || (p.id == previous_id && p.width_m != 0.0);
  }
  rebuildEdges();
}

void DloGraph::updateBilateralGeometry(int constraint_id) {
  const FeaturePoint* by_j[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  for (const auto& p : points_) {
    if (p.cls == FeatureClass::kBilateral && p.constraint_id == constraint_id &&
        p.bilateral_index >= 1 && p.bilateral_index <= 4) {
      by_j[p.bilateral_index] = &p;
    }
  }
  auto distance = [&](int k, int s) -> std::optional<double> {
    if (by_j[k] == nullptr || by_j[s] == nullptr) return std::nullopt;
    return (by_j[k]->p_B - by_j[s]->p_B).norm();
  };
  // chi for the pair (k,s) = (1,2) or (3,4); both points of a pair share it.
  std::optional<Eigen::Quaterniond> frame_of_pair[2];
  for (int pair = 0; pair < 2; ++pair) {
    const int k = 1 + 2 * pair, s = 2 + 2 * pair;
    if (by_j[k] && by_j[s]) {
      if (auto chi = bilateralChi(by_j[k]->p_B, by_j[s]->p_B)) {
        frame_of_pair[pair] = frameFromConstrainedDirection(*chi);
      }
    }
  }
  const auto t12 = distance(1, 2), t34 = distance(3, 4);
  const auto w13 = distance(1, 3), w24 = distance(2, 4);
  for (auto& p : points_) {
    if (p.cls != FeatureClass::kBilateral || p.constraint_id != constraint_id) continue;
    const int pair = p.bilateral_index <= 2 ? 0 : 1;
    const auto& t = pair == 0 ? t12 : t34;
    const auto& w = (p.bilateral_index % 2 == 1) ? w13 : w24;
    if (t) p.thickness_m = *t;
    if (w) p.width_m = *w;
    if (frame_of_pair[pair]) p.Q_B = *frame_of_pair[pair];
  }
}

void DloGraph::rebuildEdges() {
  const auto path = pathIndices();
  std::vector<Edge> edges;
  std::vector<ElasticityFit> fits;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    Edge e;
    e.from_id = points_[path[k]].id;
    e.to_id = points_[path[k + 1]].id;
    edges.push_back(e);
    // Keep the elasticity fit of a span that survives re-indexing.
    auto it = std::find_if(fits_.begin(), fits_.end(), [&](const ElasticityFit& f) {
      return f.from_id == e.from_id && f.to_id == e.to_id;
    });
    ElasticityFit fit = it != fits_.end() ? *it : ElasticityFit{};
    fit.from_id = e.from_id;
    fit.to_id = e.to_id;
    fits.push_back(fit);
  }
  // Carry over the last computed values of surviving edges; an edge split by
  // a new point (or joined by a removed one) keeps the tension of the edge it
  // comes from until the next update(), so nothing reads 0 N in between.
  std::vector<Eigen::Vector3d> vectors(edges.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < edges.size(); ++k) {
    Edge& e = edges[k];
    bool same = false;
    for (size_t j = 0; j < edges_.size() && !same; ++j) {
      if (edges_[j].from_id == e.from_id && edges_[j].to_id == e.to_id) {
        e = edges_[j];
        if (j < tension_vectors_.size()) vectors[k] = tension_vectors_[j];
        same = true;
      }
    }
    for (size_t j = 0; j < edges_.size() && !same; ++j) {
      if (edges_[j].from_id == e.from_id || edges_[j].to_id == e.to_id) {
        e.tension_N = edges_[j].tension_N;
        e.taut = edges_[j].taut;
        if (j < tension_vectors_.size()) vectors[k] = tension_vectors_[j];
        same = true;
      }
    }
  }
  edges_ = std::move(edges);
  fits_ = std::move(fits);
  tension_vectors_ = std::move(vectors);
  updateMasses();
}

void DloGraph::updateMasses() {
  // m_i: the mass of the DLO along the path shared equally among the linked
  // points (paper III-A). The hanging part beyond an end gripper is kept apart
  // in hanging_mass_kg.
  const auto path = pathIndices();
  if (path.empty()) return;
  double length = 0.0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    length += (points_[path[k + 1]].p_B - points_[path[k]].p_B).norm();
  }
  const double share = params_.mass_per_length_kg_per_m * length / static_cast<double>(path.size());
  for (auto& p : points_) p.mass_kg = p.linked ? share : 0.0;
}

void DloGraph::update(const Eigen::Vector3d& f_R_B, const Eigen::Vector3d& f_L_B) {
  updateMasses();
  const auto path = pathIndices();
  const int n_edges = static_cast<int>(edges_.size());
  if (n_edges == 0) return;
  const Eigen::Vector3d g_B(0.0, 0.0, -params_.gravity_m_per_s2);

  std::vector<Eigen::Vector3d> u(n_edges);
  for (int k = 0; k < n_edges; ++k) {
    const Eigen::Vector3d d = points_[path[k + 1]].p_B - points_[path[k]].p_B;
    edges_[k].length_m = d.norm();
    u[k] = edges_[k].length_m > 1e-12 ? Eigen::Vector3d(d / edges_[k].length_m) : Eigen::Vector3d::Zero();
  }

  auto sensed = [&](const FeaturePoint& p) -> const Eigen::Vector3d* {
    if (p.cls != FeatureClass::kGripper) return nullptr;
    return p.arm == Arm::kRight ? &f_R_B : (p.arm == Arm::kLeft ? &f_L_B : nullptr);
  };

  // Forward sweep of eq. (1): u_k f_k = f_sens - g m_k + u_{k-1} f_{k-1}.
  // A hanging, untensioned part before an end gripper acts as
  // u_{k-1} f_{k-1} = -g m_hanging. At a peg (no sensor) the tension keeps
  // its magnitude (capstan with low mu) and takes the next span's direction.
  std::vector<std::optional<double>> fwd(n_edges), bwd(n_edges);
  std::vector<Eigen::Vector3d> fwd_vec(n_edges, Eigen::Vector3d::Zero());
  {
    std::optional<Eigen::Vector3d> carried;
    const FeaturePoint& first = points_[path[0]];
    if (sensed(first)) carried = -hangingPull(first.arm);
    for (int k = 0; k < n_edges; ++k) {
      const FeaturePoint& p = points_[path[k]];
      if (const Eigen::Vector3d* f = sensed(p); f && carried) {
        const Eigen::Vector3d t = *f - g_B * p.mass_kg + *carried;
        fwd[k] = t.dot(u[k]);
        fwd_vec[k] = t;
      } else if (p.isContact() && p.cls != FeatureClass::kFullyConstrained && k > 0 && fwd[k - 1]) {
        fwd[k] = *fwd[k - 1];
        fwd_vec[k] = u[k] * *fwd[k];
      } else {
        fwd[k].reset();
      }
      carried = fwd[k] ? std::optional<Eigen::Vector3d>(fwd_vec[k]) : std::nullopt;
    }
  }
  // Backward sweep, the mirror image from the last point.
  std::vector<Eigen::Vector3d> bwd_vec(n_edges, Eigen::Vector3d::Zero());
  {
    std::optional<Eigen::Vector3d> carried;  // -u_{k+1} f_{k+1} seen from point k+1
    const FeaturePoint& last = points_[path[n_edges]];
    if (sensed(last)) carried = -hangingPull(last.arm);
    for (int k = n_edges - 1; k >= 0; --k) {
      const FeaturePoint& p = points_[path[k + 1]];
      if (const Eigen::Vector3d* f = sensed(p); f && carried) {
        const Eigen::Vector3d t = *f - g_B * p.mass_kg + *carried;  // = -u_k f_k
        bwd[k] = -t.dot(u[k]);
        bwd_vec[k] = -t;
      } else if (p.isContact() && p.cls != FeatureClass::kFullyConstrained && k + 1 < n_edges && bwd[k + 1]) {
        bwd[k] = *bwd[k + 1];
        bwd_vec[k] = u[k] * *bwd[k];
      } else {
        bwd[k].reset();
      }
      carried = bwd[k] ? std::optional<Eigen::Vector3d>(-bwd_vec[k]) : std::nullopt;
    }
  }

  // Each edge takes the value from its nearest sensor; an edge between two
  // pegs, known from both sides, takes the mean.
  int first_sensed_edge = -1, last_sensed_edge = -1;
  for (int k = 0; k < n_edges; ++k) {
    const bool from_sensor_below = sensed(points_[path[k]]) != nullptr;
    const bool from_sensor_above = sensed(points_[path[k + 1]]) != nullptr;
    Edge& e = edges_[k];
    if (from_sensor_below && fwd[k]) {
      e.tension_N = *fwd[k];
      tension_vectors_[k] = fwd_vec[k];
    } else if (from_sensor_above && bwd[k]) {
      e.tension_N = *bwd[k];
      tension_vectors_[k] = bwd_vec[k];
    } else if (fwd[k] && bwd[k]) {
      e.tension_N = 0.5 * (*fwd[k] + *bwd[k]);
      tension_vectors_[k] = u[k] * e.tension_N;
    } else if (fwd[k] || bwd[k]) {
      e.tension_N = fwd[k] ? *fwd[k] : *bwd[k];
      tension_vectors_[k] = fwd[k] ? fwd_vec[k] : bwd_vec[k];
    } else {
      e.tension_N = 0.0;
      tension_vectors_[k].setZero();
    }
    e.taut = e.tension_N > params_.taut_tension_N;
    const double w = params_.weightPerLength_N_per_m();
    e.sag_m = e.tension_N > 1e-9 ? w * e.length_m * e.length_m / (8.0 * e.tension_N)
                                 : std::numeric_limits<double>::infinity();
    e.increase_tension = e.sag_m > params_.sag_threshold_m;

    // Elasticity: exponentially weighted least-squares slope of f over d
    // while the span is taut.
    ElasticityFit& fit = fits_[k];
    if (e.taut) {
      const double lam = params_.elasticity_forgetting;
      fit.w = lam * fit.w + 1.0;
      fit.sd = lam * fit.sd + e.length_m;
      fit.sf = lam * fit.sf + e.tension_N;
      fit.sdd = lam * fit.sdd + e.length_m * e.length_m;
      fit.sdf = lam * fit.sdf + e.length_m * e.tension_N;
      const double var = fit.sdd / fit.w - (fit.sd / fit.w) * (fit.sd / fit.w);
      const double cov = fit.sdf / fit.w - (fit.sd / fit.w) * (fit.sf / fit.w);
      if (fit.w > 10.0 && var > 1e-10) e.elasticity_N_per_m = cov / var;
    }
    if (sensed(points_[path[k]]) && first_sensed_edge < 0) first_sensed_edge = k;
    if (sensed(points_[path[k + 1]])) last_sensed_edge = k;
  }
  // Capstan ratio over the DLO between the two grippers: tension at the left
  // gripper's span over the tension at the right gripper's span.
  capstan_ratio_ = 1.0;
  if (first_sensed_edge >= 0 && last_sensed_edge >= 0 && first_sensed_edge != last_sensed_edge) {
    const double fr = edges_[first_sensed_edge].tension_N;
    const double fl = edges_[last_sensed_edge].tension_N;
    if (fr > params_.taut_tension_N && fl > params_.taut_tension_N) capstan_ratio_ = fl / fr;
  }
}

Eigen::Vector3d DloGraph::tensionVector(int edge_index) const {
  if (edge_index < 0 || edge_index >= static_cast<int>(tension_vectors_.size())) return Eigen::Vector3d::Zero();
  return tension_vectors_[edge_index];
}

double DloGraph::impliedWrapAngle_rad() const {
  if (params_.friction_mu <= 0.0 || capstan_ratio_ <= 0.0) return 0.0;
  return std::abs(std::log(capstan_ratio_)) / params_.friction_mu;
}

bool DloGraph::increaseTension() const {
  // Only the spans between the two grippers are held taut by the robot.
  const auto path = pathIndices();
  int lo = -1, hi = -1;
  for (int k = 0; k < static_cast<int>(path.size()); ++k) {
    if (points_[path[k]].cls != FeatureClass::kGripper) continue;
    if (lo < 0) lo = k;
    hi = k;
  }
  for (int k = lo; k >= 0 && k < hi; ++k) {
    if (edges_[k].increase_tension) return true;
  }
  return false;
}

}  // namespace capstan::engine
