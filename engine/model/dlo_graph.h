#pragma once

#include "engine/model/edge.h"
#include "engine/model/feature_point.h"
#include "engine/model/model_params.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

/// The semantic path graph G = (V, E) of the DLO with weight per length rho
/// (paper Section III, METHOD.md section 2).
///
/// Points are kept in their order along the DLO. By convention the right
/// gripper (v_{i-1} in Algorithm 3) lies at a lower index than the left one
/// (v_{i+1}); contacts found between them are inserted in between and the
/// indices are renumbered. A point keeps its `id` through re-indexing.
///
/// The path (what edges connect) is the subsequence of *linked* points: all
/// G, U and F points, and of the B points of one hook only the one being
/// estimated, plus the one estimated just before it when its width w != 0.
///
/// Edges carry d_i, the shallow-cable sag s_i = rho g d_i^2 / (8 f_i), the
/// weight-compensated tension f_i of eq. (1) and an elasticity estimate k_i.
class DloGraph {
 public:
  explicit DloGraph(ModelParams params = {});

  /// A graph of two grippers, right then left, with their poses in {B}.
  static DloGraph betweenGrippers(const ModelParams& params, const Eigen::Vector3d& p_R_B,
                                  const Eigen::Quaterniond& Q_R_B, const Eigen::Vector3d& p_L_B,
                                  const Eigen::Quaterniond& Q_L_B);

  /// Appends a point at the end of the DLO (e.g. a fixture beyond the left
  /// gripper) and returns its id.
  int append(FeaturePoint point);
  /// Prepends a point at the start of the DLO and returns its id.
  int prepend(FeaturePoint point);
  /// Inserts a contact between two neighbouring points (adjacent in the DLO
  /// order) and re-indexes. Returns the new id, or nullopt when the ids are
  /// unknown or not neighbours.
  std::optional<int> insertBetween(int lower_id, int upper_id, FeaturePoint point);
  /// Inserts a contact among the linked points between the DLO's two ends,
  /// ordered by the projection of their positions on `u` from `origin` (the
  /// gripper-gripper line). Returns the new id, or nullopt with fewer than
  /// two linked points.
  std::optional<int> insertAlong(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, FeaturePoint point);
  /// Removes a point (e.g. a contact discarded by a recovery). False if unknown.
  bool remove(int id);

  /// All points in DLO order (index i = position in this vector).
  const std::vector<FeaturePoint>& points() const { return points_; }
  /// Edges between consecutive linked points, in DLO order.
  const std::vector<Edge>& edges() const { return edges_; }
  /// Indices (into points()) of the linked points, in order.
  std::vector<int> pathIndices() const;
  const FeaturePoint* find(int id) const;
  FeaturePoint* find(int id);
  /// Index of a point in DLO order, or -1.
  int indexOf(int id) const;
  /// The gripper point of an arm, or nullptr.
  const FeaturePoint* gripper(Arm arm) const;
  /// The pull on an arm's gripper of the DLO's end hanging beyond its
  /// grasp (eq. (1)'s weight term): its hanging mass, straight down [N];
  /// zero when the gripper is not an end of the path (past it the graph
  /// links to a fixture, which holds the DLO) or there is none.
  Eigen::Vector3d hangingPull(Arm arm) const;
  const ModelParams& params() const { return params_; }

  /// Sets a gripper's pose from forward kinematics.
  void setGripperPose(Arm arm, const Eigen::Vector3d& p_B, const Eigen::Quaterniond& Q_B);
  /// Applies the bilateral linking rule for the hook of `active_id`: only the
  /// point being estimated is linked, plus `previous_id` (the point of the
  /// same hook estimated just before, -1 for none) when its width is non-zero.
  void linkBilateral(int active_id, int previous_id);
  /// Recomputes t_i and w_i of every B point of a hook from the positions of
  /// its points (t for pairs (1,2),(3,4); w for (1,3),(2,4)) and their chi frames.
  void updateBilateralGeometry(int constraint_id);

  /// Per-tick update: equal mass shares, d_i, tensions by eq. (1) swept from
  /// both sensors, sags, the "increase tension" flags and the elasticity fits.
  /// f_R_B, f_L_B: the tool-compensated force the DLO exerts on the right and
  /// the left gripper, in {B} [N].
  void update(const Eigen::Vector3d& f_R_B, const Eigen::Vector3d& f_L_B);

  /// Tension vector u_i f_i of edge i in {B} (eq. 1 sweep), oriented from
  /// the lower to the upper point [N]. Zero for an unknown edge.
  Eigen::Vector3d tensionVector(int edge_index) const;
  /// f on the left-gripper side over f on the right-gripper side of the
  /// DLO between the grippers (1 when both are equal or unknown).
  double capstanRatio() const { return capstan_ratio_; }
  /// The wrap angle gamma implied by the capstan ratio: ln(ratio) / mu [rad].
  double impliedWrapAngle_rad() const;
  /// True when some edge between the grippers sags above s_bar.
  bool increaseTension() const;


 private:
  int addId();
  void rebuildEdges();
  void updateMasses();

  struct ElasticityFit {  // exponentially weighted least squares of f over d
    int from_id = -1, to_id = -1;
    double w = 0, sd = 0, sf = 0, sdd = 0, sdf = 0;
  };

  ModelParams params_;
  std::vector<FeaturePoint> points_;
  std::vector<Edge> edges_;
  std::vector<Eigen::Vector3d> tension_vectors_;
  std::vector<ElasticityFit> fits_;
  double capstan_ratio_ = 1.0;
  int next_id_ = 0;
};

}  // namespace capstan::engine
