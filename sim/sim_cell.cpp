// Above 400 lines on purpose: one ODE world (the cable's capsule chain and
// joints, the obstacles, the kinematic grippers with their sensor joints,
// the contact callback and the truth it keeps) whose parts share the world's
// handles and step together; split, they would pass the world around.
#include "sim/sim_cell.h"

#include "engine/io/config_error.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <random>

namespace capstan::sim {
namespace {

using engine::Arm;
using engine::Vector6d;

// ODE is initialised once per process (its colliders are global) and its
// per-thread data once per thread that builds a cell; both live until exit.
void acquireOde() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool allocated = false;
  if (!allocated) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    allocated = true;
  }
}
void releaseOde() {}

Eigen::Vector3d toEigen(const dReal* v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d rotationOf(dBodyID b) {
  const dReal* R = dBodyGetRotation(b);  // row-major 3x4
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = R[r * 4 + c];
  return M;
}

void setRotation(dBodyID b, const Eigen::Matrix3d& M) {
  dMatrix3 R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[r * 4 + c] = M(r, c);
    R[r * 4 + 3] = 0.0;
  }
  dBodySetRotation(b, R);
}

// Rotation whose z axis is `dir`.
Eigen::Matrix3d zAlong(const Eigen::Vector3d& dir) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir.normalized()).toRotationMatrix();
}

// What a geom is, for the collision callback and the ground truth.
struct GeomTag {
  enum class Kind { kTable, kCable, kPost } kind = Kind::kTable;
  int index = -1;  // cable segment or truth index
};

}  // namespace

Eigen::Quaterniond graspOrientation(const Eigen::Vector3d& cable_dir_B) {
  Eigen::Vector3d y(cable_dir_B.x(), cable_dir_B.y(), 0.0);
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitY();
  y.normalize();
  const Eigen::Vector3d z = -Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return Eigen::Quaterniond(R);
}

struct SimCell::Impl {
  const Scenario& sc;
  dWorldID world = nullptr;
  dThreadingImplementationID threading = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  std::vector<GeomTag> tags;  // stable storage for geom data
  std::vector<dBodyID> seg;
  std::vector<dGeomID> seg_geom;
  std::vector<dJointID> links;               // links[k] joins seg[k-1] and seg[k] at node k (nullptr if pinned)
  std::vector<dJointFeedback> link_fb;
  double seg_len = 0.01;
  double k_bend = 0, k_twist = 0, c_bend = 0, c_twist = 0;

  struct Bend {
    dBodyID a = nullptr;  // holder: a segment, a kinematic gripper, or nullptr = the world
    dBodyID b = nullptr;  // the (dynamic) segment
    Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();  // R_a^T R_b at rest
    Eigen::Vector3d tau_on_b = Eigen::Vector3d::Zero();     // last applied torque on b (world)
  };
  std::vector<Bend> bends;
  std::vector<int> clamp_nodes;

  struct Gripper {
    dBodyID body = nullptr;
    int node = -1;                 // the chain node at the TCP
    int holds = 0;                 // 1 at a cable end, 2 along the cable
    dJointID hold[2] = {nullptr, nullptr};
    dJointFeedback fb[2]{};
    int hold_segment[2] = {-1, -1};
    int bend_index[2] = {-1, -1};
    int taut_link = -1;  // the chain link next to the grasp on the side towards the other gripper
    Eigen::Isometry3d X_TS = Eigen::Isometry3d::Identity();
    engine::Wrench sample;
    double sample_time = 0.0;
    long sequence = 0;
    // The samples since the last takeSensorMean: their sum (force, torque) and count.
    Eigen::Matrix<double, 6, 1> window_sum = Eigen::Matrix<double, 6, 1>::Zero();
    int window_n = 0;
    // The bias's random walk away from the scenario's bias (force, torque).
    Eigen::Vector3d drift_force_N = Eigen::Vector3d::Zero(), drift_torque_Nm = Eigen::Vector3d::Zero();
  } grip[2];  // 0 right, 1 left

  bool diverged = false;
  std::vector<engine::ContactTruth> truth;
  std::vector<Eigen::Vector3d> tick_sum;  // this step's contact point sums per truth entry
  std::vector<int> tick_count;
  double next_sample = 0.0;
  std::mt19937_64 rng;
  std::mt19937_64 drift_rng;  // its own stream: the noise draws do not depend on the drift's
  std::normal_distribution<double> normal{0.0, 1.0};

  explicit Impl(const Scenario& s) : sc(s), rng(s.seed), drift_rng(s.seed ^ 0x9e3779b97f4a7c15ULL) {}

  Gripper& g(Arm a) { return grip[a == Arm::kLeft ? 1 : 0]; }
  Eigen::Isometry3d poseOf(int a) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = rotationOf(grip[a].body);
    X.translation() = toEigen(dBodyGetPosition(grip[a].body));
    return X;
  }
  const Gripper& g(Arm a) const { return grip[a == Arm::kLeft ? 1 : 0]; }
};

namespace {

// Cable layout: node positions at arc lengths k*l through the anchors.
struct Anchor {
  double s;
  Eigen::Vector3d p;
};

// A sagging curve from a to b of arc length `length` (>= chord): a vertical
// parabola-like dip found by bisection on its depth.
std::vector<Eigen::Vector3d> spanCurve(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double length) {
  constexpr int kN = 400;
  auto curve = [&](double depth) {
    std::vector<Eigen::Vector3d> pts(kN + 1);
    for (int i = 0; i <= kN; ++i) {
      const double t = static_cast<double>(i) / kN;
      pts[i] = a + t * (b - a) - depth * 4.0 * t * (1.0 - t) * Eigen::Vector3d::UnitZ();
    }
    return pts;
  };
  auto len = [](const std::vector<Eigen::Vector3d>& pts) {
    double l = 0;
    for (size_t i = 1; i < pts.size(); ++i) l += (pts[i] - pts[i - 1]).norm();
    return l;
  };
  double lo = 0.0, hi = length;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (len(curve(mid)) < length ? lo : hi) = mid;
  }
  return curve(lo);
}

// Point at arc length u along a polyline.
Eigen::Vector3d along(const std::vector<Eigen::Vector3d>& pts, double u) {
  double acc = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double d = (pts[i] - pts[i - 1]).norm();
    if (acc + d >= u || i + 1 == pts.size()) {
      const double t = d > 0 ? std::clamp((u - acc) / d, 0.0, 1.0) : 0.0;
      return pts[i - 1] + t * (pts[i] - pts[i - 1]);
    }
    acc += d;
  }
  return pts.back();
}

// A free end hangs from its anchor leaning kEndLean away from the rest of
// the cable, then lies on the table pointing away from it. Not plumb: a
// chain of rigid segments hanging exactly vertical cannot buckle, and an end
// that reaches the table as the grippers come down pushed the gripper up by
// 4 to 8 N (a real end buckles at pi^2 EI / 4 L^2, tens of mN); leaning, it
// folds over as a cable does.
constexpr double kEndLean_rad = 0.35;  // 20 deg
Eigen::Vector3d freeEnd(const Eigen::Vector3d& anchor, Eigen::Vector3d away, double distance, double radius) {
  away.z() = 0.0;
  away = away.norm() > 1e-9 ? away.normalized() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d down = std::sin(kEndLean_rad) * away - std::cos(kEndLean_rad) * Eigen::Vector3d::UnitZ();
  const double drop = std::max(anchor.z() - radius, 0.0) / std::cos(kEndLean_rad);
  if (distance <= drop) return anchor + distance * down;
  Eigen::Vector3d p = anchor + drop * down + (distance - drop) * away;
  p.z() = radius;
  return p;
}

std::vector<Eigen::Vector3d> layoutNodes(const std::vector<Anchor>& anchors, double L, int n_seg, double radius) {
  const double l = L / n_seg;
  std::vector<Eigen::Vector3d> nodes(n_seg + 1);
  const Anchor& first = anchors.front();
  const Anchor& last = anchors.back();
  for (int k = 0; k <= n_seg; ++k) {
    const double s = k * l;
    if (s <= first.s) {
      const Eigen::Vector3d away = anchors.size() > 1 ? Eigen::Vector3d(first.p - anchors[1].p) : Eigen::Vector3d::UnitY();
      nodes[k] = freeEnd(first.p, away, first.s - s, radius);
    } else if (s >= last.s) {
      const Eigen::Vector3d away =
          anchors.size() > 1 ? Eigen::Vector3d(last.p - anchors[anchors.size() - 2].p) : Eigen::Vector3d::UnitY();
      nodes[k] = freeEnd(last.p, away, s - last.s, radius);
    }
  }
  for (size_t a = 0; a + 1 < anchors.size(); ++a) {
    const double length = anchors[a + 1].s - anchors[a].s;
    const auto curve = spanCurve(anchors[a].p, anchors[a + 1].p, length);
    for (int k = 0; k <= n_seg; ++k) {
      const double s = k * l;
      if (s > anchors[a].s - 1e-12 && s < anchors[a + 1].s + 1e-12) nodes[k] = along(curve, s - anchors[a].s);
    }
  }
  return nodes;
}

}  // namespace

void simCellNearCallback(void* data, dGeomID o1, dGeomID o2);

SimCell::SimCell(const Scenario& scenario, const Eigen::Isometry3d& X_BT_right, const Eigen::Isometry3d& X_BT_left)
    : scenario_(scenario), dt_s_(1.0 / scenario.sim.physics_hz) {
  acquireOde();
  if (!dCheckConfiguration("ODE_double_precision")) {
    releaseOde();
    throw engine::ConfigError(scenario.file, "", "the installed ODE is not built with double precision");
  }
  impl_ = std::make_unique<Impl>(scenario_);
  Impl& m = *impl_;
  const Scenario& sc = scenario_;
  m.world = dWorldCreate();
  // Each world steps on its own (self-threaded) implementation, so cells on
  // different threads never share ODE's default job queue.
  m.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(m.world, dThreadingImplementationGetFunctions(m.threading), m.threading);
  dWorldSetGravity(m.world, 0, 0, -9.81);
  dWorldSetERP(m.world, 0.2);
  dWorldSetCFM(m.world, 1e-9);
  dWorldSetQuickStepNumIterations(m.world, sc.sim.iterations);
  dWorldSetContactSurfaceLayer(m.world, 1e-4);
  m.space = dHashSpaceCreate(nullptr);
  m.contacts = dJointGroupCreate(0);

  const CableChain chain = cableChain(sc.cable);
  const int n_seg = chain.segments;
  const double l = chain.segment_m;
  const double r = 0.5 * sc.cable.diameter_m;
  m.seg_len = l;
  // Tags: table, segments, then truth entries (posts and clamps).
  m.tags.reserve(1 + n_seg + 8 * sc.obstacles.size());

  // Table.
  dGeomID table = dCreatePlane(m.space, 0, 0, 1, 0);
  m.tags.push_back({GeomTag::Kind::kTable, -1});
  dGeomSetData(table, &m.tags.back());

  // Obstacles: posts (cylinders) and clamp truth entries.
  for (const auto& o : sc.obstacles) {
    for (const PostSpec& post : obstaclePosts(o)) {
      dGeomID c = dCreateCylinder(m.space, o.radius_m, o.height_m);
      dGeomSetPosition(c, post.xy_m.x(), post.xy_m.y(), 0.5 * o.height_m);
      engine::ContactTruth t;
      t.obstacle = o.name;
      t.element = post.element;
      t.cls = o.type == ObstacleSpec::Type::kPeg ? engine::FeatureClass::kUnilateral : engine::FeatureClass::kBilateral;
      t.bilateral_index = post.bilateral_index;
      t.surface_axis_point_B = Eigen::Vector3d(post.xy_m.x(), post.xy_m.y(), 0.0);
      t.surface_radius_m = o.radius_m;
      m.truth.push_back(t);
      m.tags.push_back({GeomTag::Kind::kPost, static_cast<int>(m.truth.size()) - 1});
      dGeomSetData(c, &m.tags.back());
    }
    if (o.type == ObstacleSpec::Type::kFixture) {
      engine::ContactTruth t;
      t.obstacle = o.name;
      t.element = "clamp";
      t.cls = engine::FeatureClass::kFullyConstrained;
      t.in_contact = true;
      t.contact_now_B = t.contact_mean_B = t.surface_axis_point_B = o.clamp_B_m;
      t.surface_now_B = t.surface_mean_B = o.clamp_B_m;
      m.truth.push_back(t);
    }
  }
  m.tick_sum.assign(m.truth.size(), Eigen::Vector3d::Zero());
  m.tick_count.assign(m.truth.size(), 0);

  // Grippers: kinematic bodies at the TCPs; each grasp snaps to the nearest
  // node of the chain (within half a segment of the scenario's arc length).
  const Eigen::Isometry3d* X0[2] = {&X_BT_right, &X_BT_left};
  const double s_grasp[2] = {sc.grasp_right_s_m, sc.grasp_left_s_m};
  for (int a = 0; a < 2; ++a) {
    auto& gr = m.grip[a];
    gr.body = dBodyCreate(m.world);
    dBodySetKinematic(gr.body);
    const Eigen::Vector3d p = X0[a]->translation();
    dBodySetPosition(gr.body, p.x(), p.y(), p.z());
    setRotation(gr.body, X0[a]->rotation());
    gr.node = chain.node(s_grasp[a]);
  }
  // Layout anchors: clamps and grasps at their node's arc length.
  std::vector<Anchor> anchors;
  for (const auto& o : sc.obstacles) {
    if (o.type == ObstacleSpec::Type::kFixture && o.clamps_start) {
      anchors.push_back({0.0, o.clamp_B_m});
      m.clamp_nodes.push_back(0);
    }
  }
  anchors.push_back({m.grip[0].node * l, X_BT_right.translation()});
  anchors.push_back({m.grip[1].node * l, X_BT_left.translation()});
  for (const auto& o : sc.obstacles) {
    if (o.type == ObstacleSpec::Type::kFixture && !o.clamps_start) {
      anchors.push_back({sc.cable.length_m, o.clamp_B_m});
      m.clamp_nodes.push_back(n_seg);
    }
  }
  const auto nodes = layoutNodes(anchors, sc.cable.length_m, n_seg, r);

  // Segments.
  const double mass = sc.cable.mass_per_length_kg_per_m * l;
  for (int k = 0; k < n_seg; ++k) {
    dBodyID b = dBodyCreate(m.world);
    dMass dm;
    dMassSetCapsuleTotal(&dm, mass, 3, r, l);
    // Isotropic, scaled rotational inertia: every axis gets the transverse
    // moment times inertia_scale. The true axial moment is ~30x smaller; left
    // as is, twist motion that leaks into the bending springs' damping (axes
    // tilt as the cable bends) makes the explicit step unstable.
    const double I_t = dm.I[0] * sc.sim.inertia_scale;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) dm.I[i * 4 + j] = i == j ? I_t : 0.0;
    dBodySetMass(b, &dm);
    const Eigen::Vector3d mid = 0.5 * (nodes[k] + nodes[k + 1]);
    dBodySetPosition(b, mid.x(), mid.y(), mid.z());
    setRotation(b, zAlong(nodes[k + 1] - nodes[k]));
    dBodySetLinearDamping(b, 0.0);
    dGeomID gm = dCreateCapsule(m.space, r, l);
    dGeomSetBody(gm, b);
    m.tags.push_back({GeomTag::Kind::kCable, k});
    dGeomSetData(gm, &m.tags.back());
    m.seg.push_back(b);
    m.seg_geom.push_back(gm);
  }
  // Stretch: ball joints as implicit spring-dampers, one per node except at
  // the grasps and clamps, where the cable is pinned to the gripper or the
  // world instead (so the span's force line passes through the TCP or the
  // clamp exit, as the estimators assume).
  const double h = dt_s_;
  const double k_ax = sc.cable.axial_stiffness_N / l;
  const double c_ax = 2.0 * std::sqrt(k_ax * mass);
  auto springBall = [&](dJointID j) {
    dJointSetBallParam(j, dParamERP, h * k_ax / (h * k_ax + c_ax));
    dJointSetBallParam(j, dParamCFM, 1.0 / (h * k_ax + c_ax));
  };
  std::vector<bool> pinned(n_seg + 1, false);
  for (int a = 0; a < 2; ++a) pinned[m.grip[a].node] = true;
  for (int k : m.clamp_nodes) pinned[k] = true;
  m.link_fb.resize(n_seg + 1);
  m.links.assign(n_seg + 1, nullptr);
  for (int k = 1; k < n_seg; ++k) {
    if (pinned[k]) continue;
    dJointID j = dJointCreateBall(m.world, nullptr);
    dJointAttach(j, m.seg[k - 1], m.seg[k]);
    dJointSetBallAnchor(j, nodes[k].x(), nodes[k].y(), nodes[k].z());
    springBall(j);
    dJointSetFeedback(j, &m.link_fb[k]);
    m.links[k] = j;
    m.bends.push_back({m.seg[k - 1], m.seg[k], Eigen::Matrix3d::Identity()});
  }
  // Bending and twist: explicit springs with near-critical damping, capped
  // for the explicit step. A chain's highest mode runs at twice the single
  // joint's frequency and each segment feels two neighbours' damping, so the
  // caps keep sqrt(k/I) h <= 0.3 and c h / I <= 0.1.
  {
    dMass dm;
    dBodyGetMass(m.seg[0], &dm);
    const double I_bend = dm.I[0];
    const double I_twist = dm.I[10];
    m.k_bend = std::min(sc.cable.bending_stiffness_Nm2 / l, 0.09 * I_bend / (h * h));
    m.k_twist = std::min(sc.cable.bending_stiffness_Nm2 / (1.3 * l), 0.09 * I_twist / (h * h));
    m.c_bend = std::min(2.0 * std::sqrt(m.k_bend * I_bend), 0.1 * I_bend / h);
    m.c_twist = std::min(2.0 * std::sqrt(m.k_twist * I_twist), 0.1 * I_twist / h);
  }
  // Pins: a ball joint at the node to the gripper (kinematic) or the world,
  // and a bending spring holding the segment relative to it: the clamp jaws
  // at its initial orientation; the fingers along `axis`, the gripper line
  // at the start (stop 48): a cable runs straight through a gripper's
  // fingers. Held at the initial layout's slope instead, the fingers kept
  // the sagging layout's kink for the whole run (docs/method.md "The
  // simulated cable").
  auto pin = [&](dBodyID holder, int segment, int node, dJointFeedback* fb,
                 const std::optional<Eigen::Vector3d>& axis = std::nullopt) {
    dJointID j = dJointCreateBall(m.world, nullptr);
    dJointAttach(j, m.seg[segment], holder);
    dJointSetBallAnchor(j, nodes[node].x(), nodes[node].y(), nodes[node].z());
    springBall(j);
    if (fb) dJointSetFeedback(j, fb);
    const Eigen::Matrix3d R_holder = holder ? rotationOf(holder) : Eigen::Matrix3d::Identity();
    // The segment's rest turned onto the axis by the least rotation (its
    // roll, hence the twist spring's rest, kept).
    Eigen::Matrix3d R_seg = rotationOf(m.seg[segment]);
    if (axis) R_seg = Eigen::Quaterniond::FromTwoVectors(R_seg.col(2), *axis).toRotationMatrix() * R_seg;
    m.bends.push_back({holder, m.seg[segment], R_holder.transpose() * R_seg});
    return j;
  };
  // Every held segment's axis runs along +s, which at both grasps points
  // from the right gripper towards the left (a scenario puts the left grasp
  // further along the DLO than the right).
  Eigen::Vector3d grip_line = X_BT_left.translation() - X_BT_right.translation();
  grip_line.z() = 0.0;
  grip_line = grip_line.norm() > 1e-9 ? Eigen::Vector3d(grip_line.normalized()) : Eigen::Vector3d::UnitY();
  for (int a = 0; a < 2; ++a) {
    auto& gr = m.grip[a];
    int n_holds = 0;
    for (int segment : {gr.node - 1, gr.node}) {
      if (segment < 0 || segment >= n_seg) continue;
      gr.hold_segment[n_holds] = segment;
      gr.hold[n_holds] = pin(gr.body, segment, gr.node, &gr.fb[n_holds], grip_line);
      gr.bend_index[n_holds] = static_cast<int>(m.bends.size()) - 1;
      ++n_holds;
    }
    gr.holds = n_holds;
    // The chain link on the taut side: right grasp -> towards +s, left -> -s.
    gr.taut_link = a == 0 ? gr.node + 1 : gr.node - 1;
  }
  for (int k : m.clamp_nodes) pin(nullptr, k == 0 ? 0 : n_seg - 1, k, nullptr);
  m.next_sample = dt_s_;
  sampleSensors(X_BT_right, X_BT_left);  // the first sample, at t = 0
}

SimCell::~SimCell() {
  if (impl_) {
    dJointGroupDestroy(impl_->contacts);
    dSpaceDestroy(impl_->space);
    dWorldSetStepThreadingImplementation(impl_->world, nullptr, nullptr);
    dWorldDestroy(impl_->world);
    dThreadingFreeImplementation(impl_->threading);
  }
  releaseOde();
}

int SimCell::segments() const { return static_cast<int>(impl_->seg.size()); }

void SimCell::step(const Eigen::Isometry3d& X_BT_right, const Vector6d& V_right, const Eigen::Isometry3d& X_BT_left,
                   const Vector6d& V_left) {
  Impl& m = *impl_;
  // A diverged chain is frozen: ODE's collision asserts (and aborts) on
  // non-finite or astronomically large boxes, so never hand it one.
  if (m.diverged || diverged()) {
    m.diverged = true;
    return;
  }
  // Grippers: kinematic pose at the end of the step, velocity over it.
  const Eigen::Isometry3d* X[2] = {&X_BT_right, &X_BT_left};
  const Vector6d* V[2] = {&V_right, &V_left};
  for (int a = 0; a < 2; ++a) {
    auto& gr = m.grip[a];
    const Eigen::Vector3d p = X[a]->translation();
    dBodySetPosition(gr.body, p.x(), p.y(), p.z());
    setRotation(gr.body, X[a]->rotation());
    dBodySetLinearVel(gr.body, (*V[a])[0], (*V[a])[1], (*V[a])[2]);
    dBodySetAngularVel(gr.body, (*V[a])[3], (*V[a])[4], (*V[a])[5]);
  }
  // Bending and twist springs (explicit).
  for (auto& bd : m.bends) {
    const Eigen::Matrix3d Ra = (bd.a ? rotationOf(bd.a) : Eigen::Matrix3d::Identity()) * bd.R_rest;
    const Eigen::Matrix3d Rb = rotationOf(bd.b);
    const Eigen::AngleAxisd rel(Ra.transpose() * Rb);
    const Eigen::Vector3d theta = rel.angle() * rel.axis();  // in the rest frame of b
    const Eigen::Vector3d tau_local(-m.k_bend * theta.x(), -m.k_bend * theta.y(), -m.k_twist * theta.z());
    const Eigen::Vector3d w_a = bd.a ? toEigen(dBodyGetAngularVel(bd.a)) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d w_rel = toEigen(dBodyGetAngularVel(bd.b)) - w_a;
    const Eigen::Vector3d axis = Ra.col(2);
    const Eigen::Vector3d w_twist = axis.dot(w_rel) * axis;
    bd.tau_on_b = Ra * tau_local - m.c_bend * (w_rel - w_twist) - m.c_twist * w_twist;
    dBodyAddTorque(bd.b, bd.tau_on_b.x(), bd.tau_on_b.y(), bd.tau_on_b.z());
    if (bd.a && !dBodyIsKinematic(bd.a)) dBodyAddTorque(bd.a, -bd.tau_on_b.x(), -bd.tau_on_b.y(), -bd.tau_on_b.z());
  }
  // Collisions.
  std::fill(m.tick_sum.begin(), m.tick_sum.end(), Eigen::Vector3d::Zero());
  std::fill(m.tick_count.begin(), m.tick_count.end(), 0);
  dSpaceCollide(m.space, &m, &simCellNearCallback);
  if (scenario_.sim.exact_solver) {
    dWorldStep(m.world, dt_s_);
  } else {
    dWorldQuickStep(m.world, dt_s_);
  }
  dJointGroupEmpty(m.contacts);
  time_s_ += dt_s_;

  // Ground truth: contact patches of this step and their running means.
  for (size_t i = 0; i < m.truth.size(); ++i) {
    auto& t = m.truth[i];
    if (t.cls == engine::FeatureClass::kFullyConstrained) continue;
    t.in_contact = m.tick_count[i] > 0;
    if (t.in_contact) {
      t.surface_now_B = m.tick_sum[i] / m.tick_count[i];
      // The cable's axis point at the contact: out by the cable radius from the post axis.
      Eigen::Vector2d radial = t.surface_now_B.head<2>() - t.surface_axis_point_B.head<2>();
      radial = radial.norm() > 1e-12 ? radial.normalized() : Eigen::Vector2d::UnitX();
      t.contact_now_B.head<2>() = t.surface_axis_point_B.head<2>() +
                                  (t.surface_radius_m + 0.5 * scenario_.cable.diameter_m) * radial;
      t.contact_now_B.z() = t.surface_now_B.z();
      ++t.contact_ticks;
      const double w = 1.0 / static_cast<double>(t.contact_ticks);
      t.contact_mean_B += (t.contact_now_B - t.contact_mean_B) * w;
      t.surface_mean_B += (t.surface_now_B - t.surface_mean_B) * w;
    }
  }
  // Wrist sensors, sampled at their rate.
  if (time_s_ + 1e-12 >= m.next_sample) {
    m.next_sample += 1.0 / scenario_.sensor.rate_hz;
    sampleSensors(*X[0], *X[1]);
  }
}

void SimCell::sampleSensors(const Eigen::Isometry3d& X_BT_right, const Eigen::Isometry3d& X_BT_left) {
  Impl& m = *impl_;
  const Eigen::Isometry3d* X[2] = {&X_BT_right, &X_BT_left};
  const auto& ss = scenario_.sensor;
  const Eigen::Vector3d g(0, 0, -9.81);
  for (int a = 0; a < 2; ++a) {
    auto& gr = m.grip[a];
    const Arm arm = a == 0 ? Arm::kRight : Arm::kLeft;
    const Eigen::Isometry3d X_BT = *X[a];
    const Eigen::Isometry3d X_BS = X_BT * gr.X_TS;
    const Eigen::Matrix3d R_SB = X_BS.rotation().transpose();
    const Eigen::Vector3d f_cable = trueCableForce_B(arm);
    const Eigen::Vector3d tau_T = trueCableTorque_B(arm);
    const Eigen::Vector3d p_S = X_BS.translation();
    const Eigen::Vector3d p_T = X_BT.translation();
    const Eigen::Vector3d c_tool = X_BS * ss.tool_com_S_m;
    const Eigen::Vector3d f_B = f_cable + ss.tool_mass_kg * g;
    const Eigen::Vector3d tau_S_B = tau_T + (p_T - p_S).cross(f_cable) + (c_tool - p_S).cross(ss.tool_mass_kg * g);
    auto noise = [&](double sd) {
      return Eigen::Vector3d(sd * m.normal(m.rng), sd * m.normal(m.rng), sd * m.normal(m.rng));
    };
    // The random walk: per sample a step of sigma sqrt(dt) per axis.
    const double sqrt_dt = std::sqrt(1.0 / ss.rate_hz);
    auto walk = [&](double sigma) {
      if (sigma <= 0.0) return Eigen::Vector3d::Zero().eval();
      const double sd = sigma * sqrt_dt;
      return Eigen::Vector3d(sd * m.normal(m.drift_rng), sd * m.normal(m.drift_rng), sd * m.normal(m.drift_rng));
    };
    gr.drift_force_N += walk(ss.force_drift_N_per_sqrt_s);
    gr.drift_torque_Nm += walk(ss.torque_drift_Nm_per_sqrt_s);
    gr.sample.force_N = R_SB * f_B + ss.force_bias_N + gr.drift_force_N + noise(ss.force_noise_N);
    gr.sample.torque_Nm = R_SB * tau_S_B + ss.torque_bias_Nm + gr.drift_torque_Nm + noise(ss.torque_noise_Nm);
    gr.sample_time = time_s_;
    ++gr.sequence;
    gr.window_sum.head<3>() += gr.sample.force_N;
    gr.window_sum.tail<3>() += gr.sample.torque_Nm;
    ++gr.window_n;
  }
}

void simCellNearCallback(void* data, dGeomID o1, dGeomID o2) {
  auto& m = *static_cast<SimCell::Impl*>(data);
  const auto* t1 = static_cast<const GeomTag*>(dGeomGetData(o1));
  const auto* t2 = static_cast<const GeomTag*>(dGeomGetData(o2));
  if (t1 == nullptr || t2 == nullptr) return;
  // Only cable against table or posts.
  if (t1->kind == GeomTag::Kind::kCable && t2->kind == GeomTag::Kind::kCable) return;
  if (t1->kind != GeomTag::Kind::kCable && t2->kind != GeomTag::Kind::kCable) return;
  const GeomTag* other = t1->kind == GeomTag::Kind::kCable ? t2 : t1;
  constexpr int kMax = 4;
  dContact c[kMax];
  const int n = dCollide(o1, o2, kMax, &c[0].geom, sizeof(dContact));
  for (int i = 0; i < n; ++i) {
    const dContactGeom& cg = c[i].geom;
    if (!std::isfinite(cg.normal[0]) || !std::isfinite(cg.normal[1]) || !std::isfinite(cg.normal[2]) ||
        !std::isfinite(cg.depth) || !std::isfinite(cg.pos[0])) {
      continue;  // libccd returns NaN normals when deeply inside (PLATFORM.md)
    }
    c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c[i].surface.mu = m.sc.cable.friction_mu;
    c[i].surface.soft_erp = 0.4;
    c[i].surface.soft_cfm = 1e-6;
    dJointID j = dJointCreateContact(m.world, m.contacts, &c[i]);
    dJointAttach(j, dGeomGetBody(o1), dGeomGetBody(o2));
    if (other->kind == GeomTag::Kind::kPost) {
      m.tick_sum[other->index] += Eigen::Vector3d(cg.pos[0], cg.pos[1], cg.pos[2]);
      ++m.tick_count[other->index];
    }
  }
}

const engine::Wrench& SimCell::sensorWrench(Arm arm) const { return impl_->g(arm).sample; }
double SimCell::sensorTime_s(Arm arm) const { return impl_->g(arm).sample_time; }
engine::Wrench SimCell::sensorBiasDrift(Arm arm) const {
  engine::Wrench w;
  w.force_N = impl_->g(arm).drift_force_N;
  w.torque_Nm = impl_->g(arm).drift_torque_Nm;
  return w;
}
long SimCell::sensorSequence(Arm arm) const { return impl_->g(arm).sequence; }
engine::Wrench SimCell::takeSensorMean(Arm arm) {
  auto& gr = impl_->g(arm);
  engine::Wrench w = gr.sample;
  if (gr.window_n > 0) {
    w.force_N = gr.window_sum.head<3>() / gr.window_n;
    w.torque_Nm = gr.window_sum.tail<3>() / gr.window_n;
  }
  gr.window_sum.setZero();
  gr.window_n = 0;
  return w;
}

void SimCell::setSensorOffset(Arm arm, const Eigen::Isometry3d& X_TS) {
  impl_->g(arm).X_TS = X_TS;
  sampleSensors(impl_->poseOf(0), impl_->poseOf(1));
  // The samples taken with the old offset are not this sensor's any more.
  for (auto& gr : impl_->grip) {
    gr.window_sum.head<3>() = gr.sample.force_N;
    gr.window_sum.tail<3>() = gr.sample.torque_Nm;
    gr.window_n = 1;
  }
}

Eigen::Vector3d SimCell::trueCableForce_B(Arm arm) const {
  // Each hold joins (segment = body 1, gripper = body 2); f2 is the force it
  // applies to the gripper, i.e. the cable's pull on it.
  const auto& gr = impl_->g(arm);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < gr.holds; ++i) f += toEigen(gr.fb[i].f2);
  return f;
}

Eigen::Vector3d SimCell::trueCableTorque_B(Arm arm) const {
  // About the TCP: the holds pass through it (ball joints at the TCP), so only
  // the fingers' bending reaction remains.
  const auto& gr = impl_->g(arm);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int i = 0; i < gr.holds; ++i) {
    t += toEigen(gr.fb[i].t2) - impl_->bends[gr.bend_index[i]].tau_on_b;
  }
  return t;
}

double SimCell::linkTension_N(double s_m) const {
  const Impl& m = *impl_;
  const int k = static_cast<int>(std::lround(s_m / m.seg_len));
  if (k < 0 || k >= static_cast<int>(m.links.size()) || m.links[k] == nullptr) return 0.0;
  return toEigen(m.link_fb[k].f1).norm();
}

engine::GroundTruth SimCell::truth() const {
  const Impl& m = *impl_;
  engine::GroundTruth t;
  t.valid = true;
  t.cable_radius_m = 0.5 * scenario_.cable.diameter_m;
  t.contacts = m.truth;
  const int n = static_cast<int>(m.seg.size());
  t.cable_B.reserve(n + 1);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d c = toEigen(dBodyGetPosition(m.seg[k]));
    const Eigen::Vector3d axis = rotationOf(m.seg[k]).col(2);
    if (k == 0) t.cable_B.push_back(c - 0.5 * m.seg_len * axis);
    t.cable_B.push_back(c + 0.5 * m.seg_len * axis);
  }
  double total_gap = 0.0;
  for (size_t k = 0; k < m.links.size(); ++k) {
    if (m.links[k] == nullptr) continue;
    dVector3 a1, a2;
    dJointGetBallAnchor(m.links[k], a1);
    dJointGetBallAnchor2(m.links[k], a2);
    const double gap = (toEigen(a1) - toEigen(a2)).norm();
    t.max_segment_gap_m = std::max(t.max_segment_gap_m, gap);
    total_gap += gap;
  }
  t.max_stretch = total_gap / scenario_.cable.length_m;
  auto linkForce = [&](int k) {
    return k >= 0 && k < static_cast<int>(m.links.size()) && m.links[k] ? toEigen(m.link_fb[k].f1).norm() : 0.0;
  };
  t.cable_tension_right_N = linkForce(m.grip[0].taut_link);
  t.cable_tension_left_N = linkForce(m.grip[1].taut_link);
  return t;
}

bool SimCell::diverged() const {
  if (impl_->diverged) return true;
  // Non-finite, or flung far out of any cell (100 m, 1 km/s).
  for (dBodyID b : impl_->seg) {
    const dReal* p = dBodyGetPosition(b);
    const dReal* v = dBodyGetLinearVel(b);
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(p[i]) || !std::isfinite(v[i]) || std::abs(p[i]) > 100.0 || std::abs(v[i]) > 1000.0) return true;
    }
  }
  return false;
}

bool SimCell::cablePenetratesObstacle(double tolerance_m) const {
  // The cable's axis passes through a post when a segment comes closer to the
  // post's axis than its radius (minus the tolerance) below its top.
  const auto t = truth();
  for (const auto& c : t.contacts) {
    if (c.cls == engine::FeatureClass::kFullyConstrained) continue;
    double height = 0.0;
    for (const auto& o : scenario_.obstacles) {
      if (o.name == c.obstacle) height = o.height_m;
    }
    const Eigen::Vector2d axis = c.surface_axis_point_B.head<2>();
    for (size_t k = 0; k + 1 < t.cable_B.size(); ++k) {
      const Eigen::Vector3d& a = t.cable_B[k];
      const Eigen::Vector3d& b = t.cable_B[k + 1];
      if (std::min(a.z(), b.z()) > height) continue;
      const Eigen::Vector2d ab = (b - a).head<2>();
      const double len2 = ab.squaredNorm();
      const double u = len2 > 0 ? std::clamp((axis - a.head<2>()).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const Eigen::Vector2d closest = a.head<2>() + u * ab;
      if ((closest - axis).norm() < c.surface_radius_m - tolerance_m) return true;
    }
  }
  return false;
}

}  // namespace capstan::sim
