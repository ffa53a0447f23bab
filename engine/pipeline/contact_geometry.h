#pragma once

#include "engine/estimation/estimator_params.h"
#include "engine/primitives/primitive.h"

#include <Eigen/Core>
#include <Eigen/Dense>

#include <array>
#include <cstddef>
#include <optional>

namespace capstan::engine {

/// The geometry every estimate of a DLO contact shares (Algorithm 2 line 3,
/// eq. 4-5 and our corrections, docs/method.md): the pipeline's behaviours
/// and `capstan-run demo` call these and nothing else.

/// The angle between two vectors [rad]; 0 when either is (nearly) zero.
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// The angle between the horizontal parts of a and b [rad]: in the board's
/// plane, where posts bend the DLO (the weight a wrist holds tilts its pull
/// out of it).
double planarAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// The same, signed: from b to a about +z, in (-pi, pi] [rad]; 0 when
/// either horizontal part is (nearly) zero.
double signedPlanarAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// Where a point `to` away from a wrist lies against the wrist's pull f, in
/// the board's plane: along the pull's line [m], across it [m], and the
/// angle between them [rad]; all zero when f has no horizontal part.
struct LineOffset {
  double along_m = 0.0;
  double across_m = 0.0;
  double angle_rad = 0.0;
  /// The pull runs to the point: it lies ahead on the line, within
  /// `angle_rad` of it or within `across_m` of the line (a near contact the
  /// DLO wraps: the line, tangent to the post, passes its estimate by a few mm).
  bool runsTo(double max_angle_rad, double max_across_m) const {
    return along_m > 0.0 && (angle_rad < max_angle_rad || across_m < max_across_m);
  }
  /// The point lies ahead on the line, within `max_across_m` of it.
  bool passesWithin(double max_across_m) const { return along_m > 0.0 && across_m < max_across_m; }
};
LineOffset lineOffset(const Eigen::Vector3d& f, const Eigen::Vector3d& to);
/// lineOffset(f, to).runsTo(angle_rad, across_m).
bool lineRunsTo(const Eigen::Vector3d& f, const Eigen::Vector3d& to, double angle_rad, double across_m);

/// Both wrists pull with over half of f_d (`tension_N`): both spans are
/// taut enough for their lines to tell where the DLO bends.
inline bool bothTaut(const Eigen::Vector3d& f_R, const Eigen::Vector3d& f_L, double tension_N) {
  return f_R.norm() > 0.5 * tension_N && f_L.norm() > 0.5 * tension_N;
}
/// Neither wrist pulls half the desired tension: the DLO hangs slack.
inline bool bothSlack(const Eigen::Vector3d& f_R, const Eigen::Vector3d& f_L, double tension_N) {
  return f_R.norm() < 0.5 * tension_N && f_L.norm() < 0.5 * tension_N;
}

/// Two contacts' surface offsets (each from the DLO's centre line towards
/// its obstacle, ContactRecord::surface_offset_B) more than 120 deg apart:
/// their obstacles lie on opposite sides of the DLO (a slot's two posts).
/// False when either is zero (an unknown diameter, a fixture).
bool oppositeSides(const Eigen::Vector3d& offset_a, const Eigen::Vector3d& offset_b);

/// Where the line through `a` along `f_a` crosses the one through `b` along
/// `f_b` in the board's plane (z: the mean of a's and b's); nullopt when
/// they are parallel within 1e-6 rad.
std::optional<Eigen::Vector3d> planarCrossing(const Eigen::Vector3d& a, const Eigen::Vector3d& f_a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& f_b);

/// The contacted surface under the DLO at a contact whose centre-line point
/// is p [m]: a cable radius [m] towards the obstacle, which lies along the
/// pull of the two spans (the bisector of the directions from p to the
/// spans' ends a and b: they pull the DLO against the obstacle inside its
/// bend), in the horizontal plane (the posts stand vertical). p itself when the spans are (nearly) straight or the radius
/// is unknown (0). The paper scores a contact against "the average position
/// of the contacted surface"; the lines of eq. (5) meet at the centre line.
Eigen::Vector3d contactSurfacePoint(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    double cable_radius_m);

/// Which of the wrists' torques place the lines of eq. (5)
/// (chordLineOrigin): none (the paper's lines through the TCPs), the
/// vertical plane's bending in the fingers, or that and the board plane's.
struct LineOrigin {
  bool torque = true;     ///< estimator.torque_line_origin.
  bool in_plane = false;  ///< estimator.torque_line_in_plane (with torque).
};
inline LineOrigin lineOrigin(const EstimatorParams& e) { return {e.torque_line_origin, e.torque_line_in_plane}; }

/// A wrist's pull f_B [N] as its span's: less its hanging end's
/// (DloGraph::hangingPull, as the engine is told it: a free end, its whole
/// weight) when `hanging_end_off` and there is a graph
/// (estimator.hanging_end_off).
Eigen::Vector3d spanPull(const Eigen::Vector3d& f_B, const DloGraph* graph, Arm arm, bool hanging_end_off);

/// The two wrists' lines of eq. (5) for a contact between the grippers:
/// each force turned along its span's chord (chordForce: half the span's
/// weight back out, the span's far end at p_mid), each line through where
/// the wrist's torque puts the chord (chordLineOrigin) and moved by the
/// elastica's offset for a DLO of bending stiffness EI (elasticaLineShift).
struct SpanLines {
  Eigen::Vector3d f_R = Eigen::Vector3d::Zero();  ///< right span's chord force, towards the contact [N].
  Eigen::Vector3d f_L = Eigen::Vector3d::Zero();  ///< left span's [N].
  Eigen::Vector3d o_R = Eigen::Vector3d::Zero();  ///< a point of the right line in {B} [m].
  Eigen::Vector3d o_L = Eigen::Vector3d::Zero();  ///< of the left line [m].
};
/// p_mid: the span's far end (the contact's estimate, or the grippers'
/// midpoint before it converged) [m]; rho_g: the DLO's weight per length
/// [N/m]; EI [N m^2], 0 for the paper's straight spans; `estimator`
/// says which of the wrists' torques place the lines (lineOrigin) and
/// whether each wrist's pull loses its hanging end's first (spanPull).
SpanLines spanLines(const TickContext& ctx, const Eigen::Vector3d& p_mid, double rho_g_N_per_m, double EI_Nm2,
                    const EstimatorParams& estimator);
/// The same from the grippers' positions p_R, p_L [m], the spans' pulls
/// f_R, f_L [N] and the torques about the TCPs tau_R, tau_L [N m], in {B}.
SpanLines spanLines(const Eigen::Vector3d& p_R, const Eigen::Vector3d& p_L, const Eigen::Vector3d& f_R_B,
                    const Eigen::Vector3d& f_L_B, const Eigen::Vector3d& tau_R_B, const Eigen::Vector3d& tau_L_B,
                    const Eigen::Vector3d& p_mid, double rho_g_N_per_m, double EI_Nm2, const LineOrigin& origin);

/// The paper's force propagated past a fixed contact (Algorithm 2, line 14):
/// [-f_x, -f_y, f_z] of the near wrist's force.
inline Eigen::Vector3d paperPropagatedForce(const Eigen::Vector3d& f_near) {
  return {-f_near.x(), -f_near.y(), f_near.z()};
}

/// The DLO's length between the grippers under tension T [m]: length (1 +
/// T / EA), EA <= 0 inextensible.
double stretchedLength(double length_m, double tension_N, double axial_stiffness_N);

/// Where the DLO's length puts a chained contact on the near wrist's line
/// (ours): p = p_n + s u with |p_far - p_prev| + |p_prev - p| + s = length,
/// p_prev the contact just fixed. nullopt when no s in (0, length -
/// |p_far - p_prev|) solves it.
std::optional<Eigen::Vector3d> lengthConstrainedPoint(const Eigen::Vector3d& p_n, const Eigen::Vector3d& u_dir,
                                                      const Eigen::Vector3d& p_far, const Eigen::Vector3d& p_prev,
                                                      double length_m);

/// The DLO's signed turns at two contacts a and b it lies on between the
/// grippers p_R and p_L, in the board's plane [rad]: `at_right` at the one
/// nearer p_R along the DLO, `at_left` at the other (+ counterclockwise
/// about z_B, walking from p_R to p_L).
struct TwoBends {
  double at_right = 0.0;
  double at_left = 0.0;
  double chord_m = 0.0;  ///< |a - b| in the board's plane [m].
};
TwoBends twoBends(const Eigen::Vector3d& p_R, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& p_L);
/// Whether two points the two-peg manoeuvre fixed are one post seen from
/// its two sides (ours, docs/method.md "One post met as two pegs"): they
/// lie within `max_chord_m` of each other and the DLO does not bend in an S
/// through them (the turns opposite, each at least `s_bend_rad`: the two
/// posts of a slot). A wrap on one convex post turns the DLO one way all
/// along it, but over a chord of 2 cm the turns at the two points carry 5
/// deg of error each (2 mm across the chord): only a clear S tells.
bool oneWrap(const TwoBends& bends, double max_chord_m, double s_bend_rad);

/// The elastica's offset of a chained contact's near line (ours): the shift
/// that moves the line through `p_n` along `u` (the near wrist's pull of
/// `pull_N`) onto the contact, as SpanLines moves the wrists' lines onto an
/// unchained one (elasticaLineShift), the span beyond the contact pulling
/// from `p_prev`, the chain's end. The contact is the line's point level
/// with `reference`, kept `min_along_m` from the line's origin and from
/// where it passes p_prev (zero when the two are nearer than twice that).
Eigen::Vector3d chainedLineShift(double EI_Nm2, const Eigen::Vector3d& u, double pull_N, const Eigen::Vector3d& p_n,
                                 const Eigen::Vector3d& p_prev, const Eigen::Vector3d& reference, double min_along_m);

/// The least-squares crossing of a set of lines (ours): the normal
/// equations sum(I - u u^T) p = sum((I - u u^T) p_n), one line a tick.
class LineCrossing {
 public:
  /// No lines.
  void reset();
  /// One line: unit direction u_n through p_n.
  void add(const Eigen::Vector3d& u_n, const Eigen::Vector3d& p_n);
  /// Moves a line already added with direction u_n across it by `shift`.
  void shiftLine(const Eigen::Vector3d& u_n, const Eigen::Vector3d& shift) {
    b_ += (Eigen::Matrix3d::Identity() - u_n * u_n.transpose()) * shift;
  }
  /// The widest angle of a line added from the first [rad].
  double spread_rad() const { return spread_rad_; }
  int lines() const { return n_; }
  /// The crossing (nullopt if not finite).
  std::optional<Eigen::Vector3d> crossing() const;
  /// The information the lines hold on the crossing in the board's plane:
  /// the x-y block of sum(I - u u^T), one line a tick [1]. Its smallest
  /// eigenvalue grows with the turn of the lines (0 while they are parallel).
  Eigen::Matrix2d planarInformation() const { return A_.topLeftCorner<2, 2>(); }

 private:
  Eigen::Matrix3d A_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d u0_ = Eigen::Vector3d::Zero();
  int n_ = 0;
  double spread_rad_ = 0.0;
};

/// The least-squares crossing of the near wrist's lines of eq. (4) since a
/// chained contact was detected (ours): the span from the contact just
/// fixed to the new one keeps its direction while the near span pivots
/// about the new contact, so every near line passes through it
/// (LineCrossing), and the lines before the contact's place is known are
/// kept to be moved by the elastica's offset once it is.
class NearLineTriangulation {
 public:
  void reset();
  /// One near line: unit direction u_n through p_n.
  void add(const Eigen::Vector3d& u_n, const Eigen::Vector3d& p_n);
  /// The widest angle of a line added from the first [rad].
  double spread_rad() const { return sum_.spread_rad(); }
  int lines() const { return sum_.lines(); }
  /// The crossing (nullopt if not finite).
  std::optional<Eigen::Vector3d> crossing() const { return sum_.crossing(); }
  /// LineCrossing::planarInformation of the lines.
  Eigen::Matrix2d planarInformation() const { return sum_.planarInformation(); }
  /// Lines kept until the reference is set, for it to move them.
  static constexpr int kKept = 1024;
  /// Fixes, once for this triangulation, the point the near lines' offsets
  /// are computed from (the contact's place), and moves every line added
  /// before it by shift(u, p) (Eigen::Vector3d, across the line): those are
  /// kept until then, the first kKept of them (the control tick never
  /// allocates); later ones stay as they were added. Cleared by reset.
  template <class Shift>
  void setReference(const Eigen::Vector3d& p, Shift&& shift) {
    reference_ = p;
    for (int i = 0; i < kept_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      sum_.shiftLine(kept_u_[k], shift(kept_u_[k], kept_p_[k]));
    }
    kept_ = 0;
  }
  const std::optional<Eigen::Vector3d>& reference() const { return reference_; }
  /// Drops the reference (the lines it moved stay moved); lines added from
  /// now on are kept for the next one.
  void clearReference() {
    reference_.reset();
    kept_ = 0;
  }

 private:
  std::optional<Eigen::Vector3d> reference_;
  std::array<Eigen::Vector3d, kKept> kept_u_{}, kept_p_{};
  int kept_ = 0;
  LineCrossing sum_;
};

}  // namespace capstan::engine
