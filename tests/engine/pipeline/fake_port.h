#pragma once

// Test helpers for the pipeline's behaviours: a fake MotionPort that records
// what a behaviour starts and aborts and steps the primitive like the engine
// does, and synthetic TickContexts from analytic geometry (two grippers, the
// DLO pulled straight between them or bent round pegs at known points).

// params.h is moving from engine/io/ to engine/config/ (in progress).
#include "engine/config/params.h"
#include "engine/model/dlo_graph.h"
#include "engine/pipeline/motion_port.h"
#include "engine/pipeline/pipeline_event.h"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace capstan::engine::test {

/// A MotionPort over its own graph. run() keeps the primitive pending until
/// tick() (as the engine starts it at the tick's step, after the pipeline);
/// tick() starts and steps it. The test may end or fail the active primitive.
class FakePort : public MotionPort {
 public:
  explicit FakePort(DloGraph graph) : graph_(std::move(graph)) {}

  void run(std::unique_ptr<Primitive> primitive) override {
    started.push_back(primitive ? primitive->name() : std::string("<null>"));
    active_ = std::move(primitive);
    pending_ = active_ != nullptr;
  }
  void abort(const std::string& reason) override {
    aborted.push_back(reason);
    if (active_) active_->abort(reason);
  }
  const Primitive* active() const override { return active_.get(); }
  DloGraph& graph() override { return graph_; }
  void tare(Arm arm, const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B) override {
    tares.push_back({arm, force_B, torque_B});
  }
  void tareForce(Arm arm, const Eigen::Vector3d& force_B) override { force_tares.push_back({arm, force_B, Eigen::Vector3d::Zero()}); }
  struct Tare {
    Arm arm;
    Eigen::Vector3d force_B, torque_B;
  };
  std::vector<Tare> tares;  ///< what tare() was given, in order.
  std::vector<Tare> force_tares;  ///< what tareForce() was given (torque_B zero), in order.

  /// The engine's part of a tick after the pipeline: start a pending primitive, step it.
  ArmTwists tick(const TickContext& ctx) {
    if (!active_) return {};
    if (pending_) {
      active_->start(ctx);
      pending_ = false;
    }
    return active_->step(ctx);
  }
  /// Ends the active primitive as done: A and B end on time, so one step far
  /// in the future finishes them; anything still running after it is
  /// replaced by a stub of the same name that reports kDone.
  void endActive(const TickContext& ctx) {
    if (!active_) return;
    TickContext late = ctx;
    late.safety = nullptr;
    late.t_s += 1.0e4;
    if (pending_) {
      active_->start(ctx);
      pending_ = false;
    }
    active_->step(late);
    if (active_->running()) active_ = std::make_unique<Ended>(active_->name());
  }
  /// Fails the active primitive from outside (not recorded as the behaviour's abort).
  void failActive(const std::string& reason) {
    if (active_ && pending_) {
      active_ = std::make_unique<Ended>(active_->name(), reason);
      pending_ = false;
    } else if (active_) {
      active_->abort(reason);
    }
  }
  Primitive* activeMutable() { return active_.get(); }
  template <class T>
  T* activeAs() {
    return dynamic_cast<T*>(active_.get());
  }
  bool pending() const { return pending_; }
  int countStarted(const std::string& name) const {
    return static_cast<int>(std::count(started.begin(), started.end(), name));
  }
  bool wasAborted(const std::string& reason) const {
    return std::find(aborted.begin(), aborted.end(), reason) != aborted.end();
  }

  std::vector<std::string> started;  ///< names of the primitives run(), in order.
  std::vector<std::string> aborted;  ///< reasons given to abort(), in order.

 private:
  /// A primitive that already ended: done, or failed with a reason.
  class Ended : public Primitive {
   public:
    explicit Ended(std::string name, std::string fail_reason = "") : name_(std::move(name)) {
      TickContext ctx;
      start(ctx);
      if (fail_reason.empty()) {
        finish("ended by the test");
      } else {
        fail(fail_reason);
      }
    }
    std::string name() const override { return name_; }

   protected:
    void onStart(const TickContext&) override {}
    ArmTwists onStep(const TickContext&) override { return {}; }

   private:
    std::string name_;
  };

  DloGraph graph_;
  std::unique_ptr<Primitive> active_;
  bool pending_ = false;
};

/// Production parameters (resources/params/default.yaml).
inline const Params& defaultParams() {
  static const Params p = loadParams(defaultParamsPath());
  return p;
}

/// Two grippers, right at -y and left at +y of `centre`, the DLO between
/// them; forces built from where the DLO leaves each gripper.
struct Scene {
  Eigen::Vector3d p_R = Eigen::Vector3d(0.40, -0.15, 0.03);
  Eigen::Vector3d p_L = Eigen::Vector3d(0.40, 0.15, 0.03);
  double tension_N = 2.0;
  /// The DLO's weight per length [N/m]: each span's half weight tilts the
  /// pull at the gripper down from the chord (what chordForce takes back out).
  double rho_g_N_per_m = 0.02 * 9.81;
  double t_s = 0.0;
  double dt_s = 0.004;

  /// A context with the grippers at p_R, p_L and each wrist pulled with
  /// tension_N towards `toward_R` / `toward_L` (where the DLO leaving it
  /// next touches: the other gripper or a peg).
  TickContext ctx(const Eigen::Vector3d& toward_R, const Eigen::Vector3d& toward_L) const {
    TickContext c;
    c.t_s = t_s;
    c.dt_s = dt_s;
    c.X_R.translation() = p_R;
    c.X_L.translation() = p_L;
    c.f_R_B = tension_N * (toward_R - p_R).normalized() - halfWeight(toward_R - p_R);
    c.f_L_B = tension_N * (toward_L - p_L).normalized() - halfWeight(toward_L - p_L);
    return c;
  }
  Eigen::Vector3d halfWeight(const Eigen::Vector3d& span) const {
    return Eigen::Vector3d(0.0, 0.0, 0.5 * rho_g_N_per_m * span.norm());
  }
  /// The DLO straight between the grippers.
  TickContext straight() const { return ctx(p_L, p_R); }
  /// The DLO bent round one peg at p.
  TickContext peg(const Eigen::Vector3d& p) const { return ctx(p, p); }
  /// Right span on p1, left span on p2 (two pegs, p1 nearer the right gripper).
  TickContext pegs(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) const { return ctx(p1, p2); }

  void advance() { t_s += dt_s; }
  void moveBy(const Eigen::Vector3d& d) {
    p_R += d;
    p_L += d;
  }
  DloGraph graph(const ModelParams& model) const {
    return DloGraph::betweenGrippers(model, p_R, Eigen::Quaterniond::Identity(), p_L, Eigen::Quaterniond::Identity());
  }
};

/// How many events of a kind the log holds.
inline int countEvents(const EventLog& log, PipelineEvent::Kind k) {
  const auto& all = log.all();
  return static_cast<int>(std::count_if(all.begin(), all.end(), [k](const PipelineEvent& e) { return e.kind == k; }));
}
inline int countEvents(const std::vector<PipelineEvent>& all, PipelineEvent::Kind k) {
  return static_cast<int>(std::count_if(all.begin(), all.end(), [k](const PipelineEvent& e) { return e.kind == k; }));
}
/// How many events of the log say `text` (anywhere in theirs).
inline int countEventsSaying(const EventLog& log, const std::string& text) {
  const auto& all = log.all();
  return static_cast<int>(std::count_if(all.begin(), all.end(), [&text](const PipelineEvent& e) {
    return e.text.find(text) != std::string::npos;
  }));
}

/// The contact points (not grippers) of a graph.
inline std::vector<FeaturePoint> contactPoints(const DloGraph& g) {
  std::vector<FeaturePoint> out;
  for (const auto& p : g.points()) {
    if (p.isContact()) out.push_back(p);
  }
  return out;
}

// The pegs of the tracker's and the state machine's tests, with the grippers
// at x = 0.40 (Scene): the first behind (-x) the DLO, met moving forward; the
// second between it and the left gripper, touched once the grippers moved on
// to x = 0.46 (then the DLO bends 30 deg at it).
inline const Eigen::Vector3d kPeg1(0.37, -0.03, 0.03);
inline const Eigen::Vector3d kPeg2(0.395, 0.08, 0.03);

}  // namespace capstan::engine::test
