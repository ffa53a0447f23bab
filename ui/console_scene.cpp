#include "ui/console_scene.h"

#include <map>


namespace capstan::ui {

widgets::SceneData sceneOf(const ConsoleState& s, const engine::RobotModel& robot, const widgets::SceneData& cell) {
  using engine::Arm;
  widgets::SceneData d = cell;
  const auto& m = s.snapshot.measurement;
  d.cable = m.truth.cable_B;
  for (const auto& c : m.truth.contacts) {
    if (c.contact_ticks > 0 || c.cls == engine::FeatureClass::kFullyConstrained) d.truth.push_back(c.contact_mean_B);
  }
  d.tcp_R = m.right.X_BT.translation();
  d.tcp_L = m.left.X_BT.translation();
  d.force_R = s.snapshot.f_R_B;
  d.force_L = s.snapshot.f_L_B;
  if (m.right.q_rad.size() == robot.arm(Arm::kRight).dof()) {
    for (const auto& X : robot.arm(Arm::kRight).linkPoses(m.right.q_rad)) d.robot_links.push_back(X.translation());
    d.robot_links.push_back(d.tcp_R);
    d.right_links = static_cast<int>(d.robot_links.size());
  }
  if (m.left.q_rad.size() == robot.arm(Arm::kLeft).dof()) {
    for (const auto& X : robot.arm(Arm::kLeft).linkPoses(m.left.q_rad)) d.robot_links.push_back(X.translation());
    d.robot_links.push_back(d.tcp_L);
  }
  // The URDF's visuals at the measured joints: each link's pose by name
  // (the chains' links, then each arm's sensor and TCP links).
  std::map<std::string, Eigen::Isometry3d> link_pose;
  for (Arm a : {Arm::kRight, Arm::kLeft}) {
    const engine::ArmKinematics& kin = robot.arm(a);
    const Eigen::VectorXd& q = a == Arm::kRight ? m.right.q_rad : m.left.q_rad;
    if (q.size() != kin.dof()) continue;
    const auto poses = kin.linkPoses(q);
    for (std::size_t i = 0; i < poses.size() && i < kin.linkNames().size(); ++i) link_pose[kin.linkNames()[i]] = poses[i];
    const std::string side = a == Arm::kRight ? "right" : "left";
    link_pose[side + "_ft_sensor"] = kin.sensorPose(q);
    link_pose[side + "_tcp"] = kin.tcpPose(q);
  }
  for (const auto& v : robot.visuals()) {
    const auto it = link_pose.find(v.link);
    if (it == link_pose.end()) continue;
    widgets::SceneData::Solid solid;
    using S = widgets::SceneData::Solid::Shape;
    solid.shape = v.shape == engine::LinkVisual::Shape::kBox        ? S::kBox
                  : v.shape == engine::LinkVisual::Shape::kCylinder ? S::kCylinder
                                                                   : S::kSphere;
    solid.size = v.size_m;
    solid.pose = it->second * v.X_LV;
    solid.rgba = v.rgba;
    d.robot.push_back(solid);
  }
  for (const auto& p : s.graph.points()) {
    widgets::SceneData::Point q;
    q.p = p.p_B;
    q.cls = std::string(engine::toString(p.cls))[0];
    q.R = p.Q_B.toRotationMatrix();
    q.converged = p.converged;
    q.fixed = p.fixed;
    d.points.push_back(q);
  }
  for (const auto& e : s.graph.edges()) {
    const auto* a = s.graph.find(e.from_id);
    const auto* b = s.graph.find(e.to_id);
    if (a && b) d.edges.push_back({a->p_B, b->p_B, e.tension_N});
  }
  d.has_estimate = s.has_estimate;
  d.estimate = s.estimate;
  d.covariance = s.covariance;
  return d;
}

}  // namespace capstan::ui
