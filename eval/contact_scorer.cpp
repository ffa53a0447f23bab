#include "eval/contact_scorer.h"

#include <cmath>

namespace capstan::eval {

Eigen::Vector3d ContactScore::windowMeanAbsErrorM() const {
  if (scored_estimates_B.empty() || window_truth_samples == 0) return Eigen::Vector3d::Constant(-1.0);
  const Eigen::Vector3d truth = window_truth_sum_m / static_cast<double>(window_truth_samples);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : scored_estimates_B) sum += (p - truth).cwiseAbs();
  return sum / static_cast<double>(scored_estimates_B.size());
}

Eigen::Vector3d ContactScore::meanAbsErrorM(std::size_t i, Truth kind, const engine::GroundTruth& truth) const {
  if (i >= elements.size() || scored_estimates_B.empty()) return Eigen::Vector3d::Constant(-1.0);
  const ElementWindow& w = elements[i];
  const double n = static_cast<double>(scored_estimates_B.size());
  if (kind == Truth::kRunningCentre) return w.running_abs_sum_m / n;
  if (w.touched == 0) return Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d ref = (kind == Truth::kCentreLine ? w.centre_sum_m : w.surface_sum_m) / static_cast<double>(w.touched);
  if (kind == Truth::kAxis && i < truth.contacts.size() && truth.contacts[i].surface_radius_m > 0.0) {
    ref.head<2>() = truth.contacts[i].surface_axis_point_B.head<2>();
  }
  // The contacted surface is scored with the pipeline's surface point, the
  // centre line and the axis with its centre-line point.
  const std::vector<Eigen::Vector3d>& est = kind == Truth::kSurface ? scored_surfaces_B : scored_estimates_B;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : est) sum += (p - ref).cwiseAbs();
  return sum / n;
}

Eigen::Vector3d ContactScore::runningMeanAbsErrorM() const {
  if (error_samples == 0) return Eigen::Vector3d::Constant(-1.0);
  return error_sum_m / static_cast<double>(error_samples);
}

void ContactScorer::onSnapshot(const engine::Snapshot& s) {
  const engine::GroundTruth& truth = s.measurement.truth;
  if (!s.converged_estimate || !truth.valid) return;
  const engine::ConvergedEstimate& est = *s.converged_estimate;
  ContactScore& sc = scores_[est.key];
  if (sc.truth_index < 0) {
    // The element the estimate is nearest to at convergence.
    double best = 1e9;
    for (size_t i = 0; i < truth.contacts.size(); ++i) {
      const auto& c = truth.contacts[i];
      if (c.contact_ticks == 0 && c.cls != engine::FeatureClass::kFullyConstrained) continue;
      const double d = (c.contact_mean_B - est.p_B).norm();
      if (d < best) {
        best = d;
        sc.truth_index = static_cast<int>(i);
      }
    }
  }
  if (sc.truth_index >= 0 && sc.truth_index < static_cast<int>(truth.contacts.size())) {
    if (sc.elements.size() < truth.contacts.size()) sc.elements.resize(truth.contacts.size());
    for (size_t i = 0; i < truth.contacts.size(); ++i) {
      const engine::ContactTruth& tc = truth.contacts[i];
      ContactScore::ElementWindow& w = sc.elements[i];
      w.running_abs_sum_m += (est.p_B - tc.contact_mean_B).cwiseAbs();
      if (tc.in_contact || tc.cls == engine::FeatureClass::kFullyConstrained) {
        w.centre_sum_m += tc.contact_now_B;
        w.surface_sum_m += tc.surface_now_B;
        ++w.touched;
      }
    }
    const engine::ContactTruth& tc = truth.contacts[sc.truth_index];
    sc.error_sum_m += (est.p_B - tc.contact_mean_B).cwiseAbs();
    ++sc.error_samples;
    sc.scored_estimates_B.push_back(est.p_B);
    sc.scored_surfaces_B.push_back(est.surface_B);
    if (tc.in_contact || tc.cls == engine::FeatureClass::kFullyConstrained) {
      sc.window_truth_sum_m += tc.contact_now_B;
      ++sc.window_truth_samples;
    }
  }
}

const ContactScore* ContactScorer::find(int key) const {
  const auto it = scores_.find(key);
  return it == scores_.end() ? nullptr : &it->second;
}

std::optional<Eigen::Vector3d> ContactScorer::activeTruthB(const engine::Snapshot& s) const {
  if (!s.estimate.valid) return std::nullopt;
  const ContactScore* sc = find(s.estimate.key);
  const auto& truth = s.measurement.truth.contacts;
  if (sc == nullptr || sc->truth_index < 0 || sc->truth_index >= static_cast<int>(truth.size())) return std::nullopt;
  return truth[sc->truth_index].contact_mean_B;
}

Eigen::Vector3d ContactScorer::activeErrorMm(const engine::Snapshot& s) const {
  const auto t = activeTruthB(s);
  if (!t) return Eigen::Vector3d::Constant(std::nan(""));
  return (s.estimate.p_B - *t) * 1e3;
}

std::vector<ScoredContact> scoreContacts(const std::vector<std::string>& expected_obstacles,
                                         const engine::GroundTruth& truth,
                                         const std::vector<engine::ContactRecord>& contacts,
                                         const ContactScorer& scorer) {
  std::vector<ScoredContact> out;
  for (const auto& ex : expected_obstacles) {
    for (size_t i = 0; i < truth.contacts.size(); ++i) {
      const auto& tc = truth.contacts[i];
      if (tc.obstacle != ex) continue;
      ScoredContact sc_out;
      sc_out.obstacle = tc.obstacle;
      sc_out.element = tc.element;
      sc_out.true_class = tc.cls;
      sc_out.truth_B = tc.contact_mean_B;
      for (const auto& rec : contacts) {
        const ContactScore* score = scorer.find(rec.key);
        if (score == nullptr || score->truth_index != static_cast<int>(i) || !rec.converged) continue;
        sc_out.classified = std::string(engine::toString(rec.cls));
        sc_out.converged = true;
        sc_out.convergence_s = rec.converged_s - rec.detected_s;
        sc_out.estimate_B = rec.estimate_B;
        sc_out.mean_abs_error_m = score->windowMeanAbsErrorM();
        sc_out.running_truth_error_m = score->runningMeanAbsErrorM();
        break;
      }
      out.push_back(sc_out);
    }
  }
  return out;
}

}  // namespace capstan::eval
