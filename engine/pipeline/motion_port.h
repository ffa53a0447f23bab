#pragma once

#include "engine/primitives/primitive.h"

#include <algorithm>
#include <memory>
#include <string>

namespace capstan::engine {

class DloGraph;

/// What a pipeline behaviour may do to the cell and the model: start or
/// abort a primitive, look at the one running, read and edit the graph.
/// The engine implements it; unit tests give a fake. Nothing else of the
/// engine is reachable from a behaviour.
class MotionPort {
 public:
  virtual ~MotionPort() = default;
  /// Starts a primitive at this tick's step (replacing the active one).
  virtual void run(std::unique_ptr<Primitive> primitive) = 0;
  /// Stops the active primitive with a reason (it reports kFailed).
  virtual void abort(const std::string& reason) = 0;
  /// The active primitive, or nullptr.
  virtual const Primitive* active() const = 0;
  virtual DloGraph& graph() = 0;
  /// Takes a residual off an arm's wrench from this tick on: `force_B` [N]
  /// and `torque_B` [N m] about the TCP, in {B} at the wrist's present pose
  /// (re-zeroing the sensor there; WristTare).
  virtual void tare(Arm arm, const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B) = 0;
  /// Takes a force bias off an arm's sensor from this tick on: `force_B`
  /// [N] in {B} at the wrist's present pose; the sensor's torque bias stays,
  /// so the TCP's torque loses the force's moment too (WristDrift).
  virtual void tareForce(Arm arm, const Eigen::Vector3d& force_B) = 0;
};

/// No primitive, or the active one no longer runs.
inline bool primitiveEnded(const MotionPort& port) {
  const Primitive* p = port.active();
  return p == nullptr || !p->running();
}

/// A wrist's force past `fraction` of the safety tension limit while a
/// primitive runs: a search leg turns back, C circles back (ours,
/// PipelineParams::turn_back_fraction).
inline bool nearTensionLimit(const TickContext& ctx, const MotionPort& port, double fraction) {
  const double limit_N = ctx.safety ? ctx.safety->max_tension_N : 0.0;
  const Primitive* p = port.active();
  return limit_N > 0.0 && p && p->running() && std::max(ctx.f_R_B.norm(), ctx.f_L_B.norm()) > fraction * limit_N;
}

/// A move's turn-back before the tension limit (ours: a search leg, the
/// two-peg manoeuvre's C). Armed once the tension was under the turn-back
/// level while the primitive ran (a move may start near it); due() says,
/// once, that the caller should stop the move now. After it fired it is
/// armed again only once the tension fell kRearmBand of the limit under the
/// level: the leg that follows starts at it, and one tick of noise under it
/// turned that leg back too (two-slot cell 11 of the tuning seed lost its
/// backward leg, and the back posts, 8 ms after the forward one turned back).
/// The band is kept through disarm() (the two-peg manoeuvre's next C); a
/// new TurnBack (the probe's turns) has none. The re-arm level never falls
/// under half the turn-back level: with a turn_back_fraction under 0.2 the
/// band would put it near zero, and the move would never turn back again
/// (at the default 0.85 it is 0.75). letGo() disarms it too, and a pull
/// that goes on rising halfway from the level to the limit fires it
/// anyway, once, until it re-arms (a search leg starting with the last
/// leg's pull, SearchBehaviour).
class TurnBack {
 public:
  static constexpr double kRearmBand = 0.1;  // of the safety tension limit

  explicit TurnBack(bool armed) : armed_(armed) {}
  void disarm() { armed_ = false; }
  void letGo() {
    armed_ = false;
    let_go_ = true;
  }
  /// Whether it would fire now on the tension near the limit (the tension
  /// fell under the re-arm level while a primitive ran since it last fired).
  bool armed() const { return armed_; }
  bool due(const TickContext& ctx, const MotionPort& port, double fraction) {
    const bool near_limit = nearTensionLimit(ctx, port, fraction);
    const double rearm = fired_ ? std::max(fraction - kRearmBand, 0.5 * fraction) : fraction;
    if (!nearTensionLimit(ctx, port, rearm) && !primitiveEnded(port)) {
      armed_ = true;
      let_go_ = false;
    }
    if (let_go_ && nearTensionLimit(ctx, port, 0.5 * (fraction + 1.0))) {
      let_go_ = false;
      return true;
    }
    if (!armed_ || !near_limit) return false;
    armed_ = false;
    fired_ = true;
    return true;
  }

 private:
  bool armed_;
  bool let_go_ = false;
  bool fired_ = false;
};

}  // namespace capstan::engine
