#include "engine/pipeline/classification.h"

#include "engine/model/dlo_graph.h"

#include <cstdio>

namespace capstan::engine {

void classifyContacts(const TickContext& ctx, double pairing_m, ContactBook& book, MotionPort& port) {
  std::vector<ContactRecord>& contacts = book.contacts;
  // Met moving forward and backward, close together: the two sides of a slot.
  std::vector<int> forward, backward;
  for (int i = 0; i < static_cast<int>(contacts.size()); ++i) {
    if (!contacts[i].converged) continue;
    (contacts[i].sweep_leg > 0 ? forward : backward).push_back(i);
  }
  std::vector<int> pair_of(contacts.size(), -1);
  for (int b : backward) {
    int best = -1;
    double best_d = pairing_m;
    for (int f : forward) {
      if (pair_of[f] >= 0) continue;
      const double d = (contacts[f].estimate_B - contacts[b].estimate_B).head<2>().norm();
      if (d < best_d) {
        best_d = d;
        best = f;
      }
    }
    if (best >= 0) {
      pair_of[best] = b;
      pair_of[b] = best;
    }
  }
  DloGraph& graph = port.graph();
  int hook = 0, j_next = 1;
  for (int f : forward) {
    if (pair_of[f] < 0) continue;
    const int b = pair_of[f];
    for (int k : {f, b}) {
      contacts[k].cls = FeatureClass::kBilateral;
      contacts[k].bilateral_index = k == f ? j_next : j_next + 1;
      if (FeaturePoint* fp = graph.find(contacts[k].point_id)) {
        fp->cls = FeatureClass::kBilateral;
        fp->bilateral_index = contacts[k].bilateral_index;
        fp->constraint_id = hook;
      }
    }
    j_next += 2;
  }
  if (j_next > 1) {
    graph.updateBilateralGeometry(hook);
    ++hook;
  }
  for (const auto& rec : contacts) {
    if (!rec.converged) continue;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s", std::string(toString(rec.cls)).c_str(),
                  rec.cls == FeatureClass::kBilateral ? (" j=" + std::to_string(rec.bilateral_index)).c_str() : "");
    book.events.push(PipelineEvent::Kind::kClassified, ctx.t_s, rec.point_id, buf);
  }
}

}  // namespace capstan::engine
