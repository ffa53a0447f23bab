#pragma once

#include "engine/estimation/contact_estimator.h"
#include "engine/estimation/convergence_monitor.h"
#include "engine/pipeline/contact_record.h"
#include "engine/pipeline/motion_port.h"
#include "engine/pipeline/pipeline_event.h"

#include <optional>
#include <vector>

namespace capstan::engine {

/// What the pipeline's behaviours share: the contacts estimated so far, the
/// one being estimated with its filter and convergence monitor, the contact
/// fixed last (p_{i-1} of the chain), the span the chain goes on along, and
/// the events. Plain data with the few operations every behaviour makes the
/// same way.
struct ContactBook {
  explicit ContactBook(const EstimatorParams& p) : est(p), mon(p) {}

  std::vector<ContactRecord> contacts;
  int active = -1;                                  ///< index into contacts, -1 none.
  std::optional<Eigen::Vector3d> last_fixed;        ///< p_{i-1} once a contact of this chain is fixed [m].
  Arm chain_side = Arm::kLeft;                      ///< the span a new contact after p_i bent.
  /// The chain's ends: the fixed contact nearest each gripper along the DLO
  /// (the first contact of a chain is both). A new contact bends the span
  /// between one of them and its gripper.
  std::optional<Eigen::Vector3d> chain_end_R, chain_end_L;
  ContactEstimator est;                             ///< the active contact's filter (eq. 3 or 5).
  ConvergenceMonitor mon;                           ///< and its monitor.
  EventLog events;
  /// This tick's converged estimate (the tick's step clears it).
  std::optional<ConvergedEstimate> converged_estimate;

  ContactRecord* activeRecord() { return active >= 0 ? &contacts[active] : nullptr; }
  const ContactRecord* activeRecord() const { return active >= 0 ? &contacts[active] : nullptr; }
  /// Appends a record (a fresh key) as the active one and restarts the filter and monitor.
  ContactRecord& open(ContactRecord rec);
  /// Drops the active record (it never became a feature point, or leaned on two pegs).
  void eraseActive();
  /// Drops the active record and the graph point it converged into (an
  /// estimate that turned out to be no contact of its own).
  void discardActive(MotionPort& port);
  /// p_i as the pipeline fixes it and routes about it: the monitor's
  /// accepted estimate, or the held one (EstimatorParams::hold_bend_rad).
  /// The new-contact and two-peg tests keep the monitor's: they ask whether
  /// the lines still pass where they did.
  Eigen::Vector3d pointOf(const ContactRecord& rec) const;
  /// Fixes the active contact in the graph at pointOf if it converged (the
  /// "fixed" event) and leaves none active. One that did not converge is
  /// said (a "recovery" event: when it was met, why it ends).
  void fixActive(const TickContext& ctx, MotionPort& port, const char* why);
  /// Drops the active record, saying so if it had not converged.
  void dropActive(const TickContext& ctx, const char* why);
  /// The active contact's estimation ends: fixed if it converged, dropped
  /// (and said) if not.
  void closeActive(const TickContext& ctx, MotionPort& port, const char* why);
  /// The chain ends (the DLO left its contacts: a sweep reversed, a
  /// release, the two-peg manoeuvre's next move): no p_{i-1}, no ends.
  void endChain() {
    last_fixed.reset();
    chain_end_R.reset();
    chain_end_L.reset();
  }
  /// The end of the chain on a span.
  const std::optional<Eigen::Vector3d>& chainEnd(Arm side) const {
    return side == Arm::kRight ? chain_end_R : chain_end_L;
  }
  std::optional<Eigen::Vector3d>& chainEnd(Arm side) { return side == Arm::kRight ? chain_end_R : chain_end_L; }
  /// Publishes the active contact's estimate as this tick's
  /// ConvergedEstimate when it converged and is not fixed.
  void publishConvergedEstimate();

 private:
  void sayUnestimated(const TickContext& ctx, const ContactRecord& rec, const char* why);

  int next_key_ = 0;
};

}  // namespace capstan::engine
