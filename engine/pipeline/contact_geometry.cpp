#include "engine/pipeline/contact_geometry.h"

#include "engine/model/tool_compensation.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace capstan::engine {

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double n = a.norm() * b.norm();
  if (n < 1e-12) return 0.0;
  return std::acos(std::clamp(a.dot(b) / n, -1.0, 1.0));
}

double planarAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return angleBetween(Eigen::Vector3d(a.x(), a.y(), 0.0), Eigen::Vector3d(b.x(), b.y(), 0.0));
}

double signedPlanarAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double cross = b.x() * a.y() - b.y() * a.x(), dot = a.x() * b.x() + a.y() * b.y();
  if (std::hypot(a.x(), a.y()) < 1e-12 || std::hypot(b.x(), b.y()) < 1e-12) return 0.0;
  return std::atan2(cross, dot);
}

LineOffset lineOffset(const Eigen::Vector3d& f, const Eigen::Vector3d& to) {
  LineOffset o;
  if (f.head<2>().norm() < 1e-9) return o;
  const Eigen::Vector2d u = f.head<2>().normalized(), v = to.head<2>();
  o.along_m = u.dot(v);
  o.across_m = std::abs(u.x() * v.y() - u.y() * v.x());
  o.angle_rad = planarAngle(f, to);
  return o;
}

bool lineRunsTo(const Eigen::Vector3d& f, const Eigen::Vector3d& to, double angle_rad, double across_m) {
  return lineOffset(f, to).runsTo(angle_rad, across_m);
}

bool oppositeSides(const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b) {
  if (offset_a.norm() < 1e-9 || offset_b.norm() < 1e-9) return false;
  return offset_a.normalized().dot(offset_b.normalized()) < -0.5;
}

std::optional<Eigen::Vector3d> planarCrossing(const Eigen::Vector3d& a, const Eigen::Vector3d& f_a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& f_b) {
  if (f_a.head<2>().norm() < 1e-12 || f_b.head<2>().norm() < 1e-12) return std::nullopt;
  const Eigen::Vector2d u = f_a.head<2>().normalized(), v = f_b.head<2>().normalized();
  const double det = u.x() * v.y() - u.y() * v.x();  // sin of the angle between them
  if (std::abs(det) < 1e-6) return std::nullopt;
  const Eigen::Vector2d d = (b - a).head<2>();
  const double s = (d.x() * v.y() - d.y() * v.x()) / det;  // along u from a
  const Eigen::Vector2d p = a.head<2>() + s * u;
  return Eigen::Vector3d(p.x(), p.y(), 0.5 * (a.z() + b.z()));
}

TwoBends twoBends(const Eigen::Vector3d& p_R, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& p_L) {
  const bool a_first = (a - p_R).head<2>().norm() <= (b - p_R).head<2>().norm();
  const Eigen::Vector3d& n = a_first ? a : b;  // nearer the right gripper
  const Eigen::Vector3d& f = a_first ? b : a;
  TwoBends t;
  t.at_right = signedPlanarAngle(f - n, n - p_R);
  t.at_left = signedPlanarAngle(p_L - f, f - n);
  t.chord_m = (a - b).head<2>().norm();
  return t;
}

bool oneWrap(const TwoBends& t, double max_chord_m, double s_bend_rad) {
  const bool s_bend =
      t.at_right * t.at_left < 0.0 && std::abs(t.at_right) >= s_bend_rad && std::abs(t.at_left) >= s_bend_rad;
  return t.chord_m <= max_chord_m && !s_bend;
}

Eigen::Vector3d spanPull(const Eigen::Vector3d& f_B, const DloGraph* graph, Arm arm, bool hanging_end_off) {
  // The wrist holds its span and the end beyond its grasp; eq. (5)'s line
  // is the span's (ours, stop 48). Left in, the end's weight tilted each
  // line down by W_end / T: 1.5 to 3 mm at a contact 0.1 to 0.2 m away
  // (a 10 cm end of a 32 g/m DLO at 2 N). The end's moment about the TCP
  // stays: the tare took it off with the torque bias (WristTare).
  return hanging_end_off && graph ? Eigen::Vector3d(f_B - graph->hangingPull(arm)) : f_B;
}

SpanLines spanLines(const TickContext& ctx, const Eigen::Vector3d& p_mid, double rho_g, double EI,
                    const EstimatorParams& estimator) {
  const bool end_off = estimator.hanging_end_off;
  return spanLines(ctx.X_R.translation(), ctx.X_L.translation(), spanPull(ctx.f_R_B, ctx.graph, Arm::kRight, end_off),
                   spanPull(ctx.f_L_B, ctx.graph, Arm::kLeft, end_off), ctx.tau_R_B, ctx.tau_L_B, p_mid, rho_g, EI,
                   lineOrigin(estimator));
}

SpanLines spanLines(const Eigen::Vector3d& p_R, const Eigen::Vector3d& p_L, const Eigen::Vector3d& f_R_B,
                    const Eigen::Vector3d& f_L_B, const Eigen::Vector3d& tau_R_B, const Eigen::Vector3d& tau_L_B,
                    const Eigen::Vector3d& p_mid, double rho_g, double EI, const LineOrigin& origin) {
  // Without the torque's origin the lines pass through the TCPs (a zero torque).
  const Eigen::Vector3d none = Eigen::Vector3d::Zero();
  const Eigen::Vector3d& t_R = origin.torque ? tau_R_B : none;
  const Eigen::Vector3d& t_L = origin.torque ? tau_L_B : none;
  SpanLines s;
  s.f_R = chordForce(f_R_B, p_R, p_mid, rho_g);
  s.f_L = chordForce(f_L_B, p_L, p_mid, rho_g);
  s.o_R = chordLineOrigin(p_R, s.f_R, t_R, origin.in_plane) + elasticaLineShift(EI, s.f_R, s.f_L);
  s.o_L = chordLineOrigin(p_L, s.f_L, t_L, origin.in_plane) + elasticaLineShift(EI, s.f_L, s.f_R);
  return s;
}

Eigen::Vector3d contactSurfacePoint(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    double cable_radius_m) {
  const Eigen::Vector3d da = a - p, db = b - p;
  if (cable_radius_m <= 0.0 || da.norm() < 1e-9 || db.norm() < 1e-9) return p;
  Eigen::Vector3d pull = da.normalized() + db.normalized();
  pull.z() = 0.0;
  if (pull.norm() < 1e-3) return p;  // straight through: no side to the contact
  return p + cable_radius_m * pull.normalized();
}

double stretchedLength(double length_m, double tension_N, double axial_stiffness_N) {
  return length_m * (1.0 + (axial_stiffness_N > 0.0 ? tension_N / axial_stiffness_N : 0.0));
}

std::optional<Eigen::Vector3d> lengthConstrainedPoint(const Eigen::Vector3d& p_n, const Eigen::Vector3d& u_dir,
                                                      const Eigen::Vector3d& p_far, const Eigen::Vector3d& p_prev,
                                                      double length_m) {
  const Eigen::Vector3d d = p_prev - p_n;
  const double c = length_m - (p_far - p_prev).norm();
  const double den = 2.0 * (c - d.dot(u_dir));
  const double sl = den > 1e-9 ? (c * c - d.squaredNorm()) / den : -1.0;
  if (sl > 0.0 && sl < c) return p_n + sl * u_dir;
  return std::nullopt;
}

Eigen::Vector3d chainedLineShift(double EI_Nm2, const Eigen::Vector3d& u, double pull_N, const Eigen::Vector3d& p_n,
                                 const Eigen::Vector3d& p_prev, const Eigen::Vector3d& reference, double min_along_m) {
  const double lo = min_along_m, hi = u.dot(p_prev - p_n) - min_along_m;
  if (hi <= lo) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d contact = p_n + std::clamp(u.dot(reference - p_n), lo, hi) * u;
  if ((contact - p_prev).norm() < 1e-9) return Eigen::Vector3d::Zero();
  return elasticaLineShift(EI_Nm2, pull_N * u, pull_N * (contact - p_prev).normalized());
}

void LineCrossing::reset() {
  A_.setZero();
  b_.setZero();
  u0_.setZero();
  n_ = 0;
  spread_rad_ = 0.0;
}

void LineCrossing::add(const Eigen::Vector3d& u_n, const Eigen::Vector3d& p_n) {
  const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - u_n * u_n.transpose();  // G(f) / |f|^2
  if (n_ == 0) u0_ = u_n;
  A_ += M;
  b_ += M * p_n;
  ++n_;
  spread_rad_ = std::max(spread_rad_, angleBetween(u_n, u0_));
}

std::optional<Eigen::Vector3d> LineCrossing::crossing() const {
  const Eigen::Vector3d p = A_.ldlt().solve(b_);
  if (!p.allFinite()) return std::nullopt;
  return p;
}

void NearLineTriangulation::reset() {
  sum_.reset();
  reference_.reset();
  kept_ = 0;
}

void NearLineTriangulation::add(const Eigen::Vector3d& u_n, const Eigen::Vector3d& p_n) {
  sum_.add(u_n, p_n);
  if (!reference_ && kept_ < kKept) {
    kept_u_[static_cast<std::size_t>(kept_)] = u_n;
    kept_p_[static_cast<std::size_t>(kept_)] = p_n;
    ++kept_;
  }
}

}  // namespace capstan::engine
