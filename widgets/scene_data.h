#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace capstan::widgets {

/// Plain values the 3D view draws: the cell and the semantic graph, in {B} [m].
/// Widgets know nothing of ODE or the engine; the console fills this.
struct SceneData {
  struct Post { Eigen::Vector3d base; double radius = 0.005, height = 0.06; };
  struct Box { Eigen::Vector3d center, size; };
  struct Point {
    Eigen::Vector3d p;
    char cls = 'G';                 ///< 'G', 'U', 'B', 'F'.
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< frame axes (columns).
    bool converged = false, fixed = false;
  };
  struct Edge { Eigen::Vector3d a, b; double tension_N = 0.0; };
  /// A visual of the robot's URDF at its link's pose: box (size x y z),
  /// cylinder (radius, length; axis z) or sphere (radius).
  struct Solid {
    enum class Shape { kBox, kCylinder, kSphere };
    Shape shape = Shape::kBox;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< in {B}.
    Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
  };
  std::vector<Post> posts;          ///< pegs and hook posts.
  std::vector<Box> fixtures;        ///< fixture blocks.
  std::vector<Eigen::Vector3d> cable;  ///< the simulated cable's nodes.
  std::vector<Eigen::Vector3d> robot_links;  ///< link frame origins of both arms (drawn as a chain).
  int right_links = 0;              ///< the first right_links entries are the right arm.
  std::vector<Solid> robot;         ///< the URDF's visuals at the measured joints (drawn instead of the chains).
  Eigen::Vector3d tcp_R = Eigen::Vector3d::Zero(), tcp_L = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_R = Eigen::Vector3d::Zero(), force_L = Eigen::Vector3d::Zero();  ///< DLO pull [N].
  std::vector<Point> points;        ///< feature points of the graph.
  std::vector<Edge> edges;          ///< edges of the graph.
  bool has_estimate = false;
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< [m^2]
  std::vector<Eigen::Vector3d> truth;  ///< ground-truth contacts (sim).
  int selected = -1;                ///< the feature point the operator selected (index into points, -1 none).
};

}  // namespace capstan::widgets
