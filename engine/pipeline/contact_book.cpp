#include "engine/pipeline/contact_book.h"

#include "engine/model/dlo_graph.h"

#include <cstdio>

namespace capstan::engine {

ContactRecord& ContactBook::open(ContactRecord rec) {
  rec.key = next_key_++;
  contacts.push_back(rec);
  active = static_cast<int>(contacts.size()) - 1;
  est.reset();
  mon.reset();
  return contacts.back();
}

void ContactBook::eraseActive() {
  if (active < 0) return;
  contacts.erase(contacts.begin() + active);
  active = -1;
}

void ContactBook::discardActive(MotionPort& port) {
  if (active < 0) return;
  if (contacts[active].point_id >= 0) port.graph().remove(contacts[active].point_id);
  eraseActive();
}

Eigen::Vector3d ContactBook::pointOf(const ContactRecord& rec) const {
  // The monitor's accepted estimate, unless the point holds (the estimator
  // ran on under it as the DLO wrapped the contact).
  return rec.held ? rec.estimate_B : mon.accepted().value_or(rec.estimate_B);
}

void ContactBook::fixActive(const TickContext& ctx, MotionPort& port, const char* why) {
  if (active < 0) return;
  ContactRecord& rec = contacts[active];
  if (rec.converged && !rec.fixed) {
    rec.fixed = true;
    rec.fixed_s = ctx.t_s;
    rec.estimate_B = pointOf(rec);
    if (FeaturePoint* fp = port.graph().find(rec.point_id)) {
      fp->p_B = rec.estimate_B;
      fp->surface_B = rec.surfaceB();
      fp->fixed = true;
    }
    // The first contact of a chain is both its ends; a chained one the end
    // on the span it bent.
    if (!last_fixed) {
      chain_end_R = chain_end_L = rec.estimate_B;
    } else {
      chainEnd(chain_side) = rec.estimate_B;
    }
    last_fixed = rec.estimate_B;
    events.push(PipelineEvent::Kind::kFixed, ctx.t_s, rec.point_id,
                "p_i fixed at " + mmText(rec.estimate_B) + " (" + why + ")");
  } else if (!rec.converged) {
    sayUnestimated(ctx, rec, why);
  }
  active = -1;
}

void ContactBook::dropActive(const TickContext& ctx, const char* why) {
  if (active < 0) return;
  if (!contacts[active].converged) sayUnestimated(ctx, contacts[active], why);
  eraseActive();
}

void ContactBook::closeActive(const TickContext& ctx, MotionPort& port, const char* why) {
  if (active >= 0 && !contacts[active].converged) {
    dropActive(ctx, why);
  } else {
    fixActive(ctx, port, why);
  }
}

void ContactBook::sayUnestimated(const TickContext& ctx, const ContactRecord& rec, const char* why) {
  char buf[192];
  std::snprintf(buf, sizeof buf, "a contact met at %.2f s left unestimated (%s before its estimate converged)",
                rec.detected_s, why);
  events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
}

void ContactBook::publishConvergedEstimate() {
  const ContactRecord* rec = activeRecord();
  if (rec == nullptr || !rec->converged || rec->fixed) return;
  converged_estimate = ConvergedEstimate{rec->key, rec->estimate_B, rec->surfaceB()};
}

}  // namespace capstan::engine
