#pragma once

#include "engine/pipeline/contact_book.h"

#include <Eigen/Geometry>

namespace capstan::engine {

/// The tare kept up while the DLO hangs free (ours; docs/method.md "The
/// wrists' drift is followed while the DLO hangs free"). A wrist re-zeroed
/// at the start drifts from then on (a strain-gauge sensor's bias walks
/// with temperature and time); across the gripper line a few mN turn
/// eq. (5)'s lines by a milliradian at 2 N, which, where the DLO bends a
/// few degrees at a peg, moves their crossing millimetres along the DLO.
///
/// Until the first contact the DLO hangs straight and taut between the
/// grippers: across the gripper line (horizontally) no force but the
/// drift, while the grippers do not move across it. Moving across it (the
/// search's legs) the simulated DLO pulls back by 5 to 10 mN at 6 mm/s
/// with no drift at all (`--ideal-world`, configuration 2): that is the
/// motion's, not the sensor's, and is not followed. So on the ticks the
/// caller judges free (both wrists over half f_d, within half the contact
/// angle of the line) while no contact is known, once neither gripper has
/// moved across the line faster than kStill_m_s for kStillFor_s (the
/// motion's pull dies away after a leg ends), each wrist's pull across the
/// line is followed with the time constant PipelineParams::drift_tau_s:
/// through the fixture check (held, not yet applied: a fixture found there
/// would make it the clamp's) and through the search until its first
/// contact (applied, MotionPort::tareForce: a force bias, the sensor's
/// torque bias stays), up to drift_max_N in all. A tick that is not free
/// (a dip of tension) pauses it; the first contact ends it. Along the line
/// the pull is the unknown tension, and vertically the DLO's weight: both
/// left to the tare.
class WristDrift {
 public:
  explicit WristDrift(const PipelineParams& pipeline) : pipeline_(pipeline) {}
  void start();
  /// One tick. `contact`: a contact is known or in hand (the following
  /// ends, for good); `free_taut`: the DLO hangs straight and taut between
  /// the grippers (the caller's judgement); `apply`: what was followed may
  /// be taken off the wrists now.
  void step(const TickContext& ctx, bool contact, bool free_taut, bool apply, ContactBook& book, MotionPort& port);
  /// The following ends (the first contact, or the search's end): an event
  /// says what was taken off, if anything was.
  void close(const TickContext& ctx, ContactBook& book);
  /// The drift followed on each wrist since the tare, in {B} [N].
  const Eigen::Vector3d& followedRight() const { return followed_R_; }
  const Eigen::Vector3d& followedLeft() const { return followed_L_; }
  /// What has been taken off each wrist, in {B} [N].
  const Eigen::Vector3d& takenRight() const { return taken_R_; }
  const Eigen::Vector3d& takenLeft() const { return taken_L_; }
  /// Seconds of ticks it has followed.
  double followedSeconds() const { return followed_s_; }

  /// Across-the-line speed below which a gripper counts as still [m/s]
  /// (a search leg runs at 6 mm/s).
  static constexpr double kStill_m_s = 0.001;
  /// How long the grippers must have been still before a tick is followed [s].
  static constexpr double kStillFor_s = 0.5;

 private:
  PipelineParams pipeline_;
  Eigen::Vector3d followed_R_ = Eigen::Vector3d::Zero(), followed_L_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d taken_R_ = Eigen::Vector3d::Zero(), taken_L_ = Eigen::Vector3d::Zero();
  double followed_s_ = 0.0;
  long still_ticks_ = 0;
  bool applied_ = false;
  bool closed_ = false;
};

}  // namespace capstan::engine
