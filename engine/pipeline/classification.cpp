#include "engine/pipeline/classification.h"

#include "engine/model/dlo_graph.h"
#include "engine/pipeline/contact_geometry.h"

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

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
  std::vector<std::pair<int, int>> pairs;  // (j, j + 1): the one met forward first
  // The unpaired candidate nearest contact x in the board's plane, within
  // pairing_m; -1 if none.
  const auto nearest = [&](int x, const std::vector<int>& candidates) {
    int best = -1;
    double best_d = pairing_m;
    for (int c : candidates) {
      if (pair_of[c] >= 0) continue;
      const double d = (contacts[c].estimate_B - contacts[x].estimate_B).head<2>().norm();
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
    return best;
  };
  const auto pair = [&](int first, int second) {
    pair_of[first] = second;
    pair_of[second] = first;
    pairs.emplace_back(first, second);
  };
  for (int b : backward) {
    if (const int f = nearest(b, forward); f >= 0) pair(f, b);
  }
  std::sort(pairs.begin(), pairs.end());  // j in the order the forward ones were met
  // Ours: two contacts left unpaired, close together, whose obstacles lie
  // on opposite sides of the DLO (their surface offsets, oppositeSides) are
  // a slot's two posts too, whatever leg met them. The two-peg manoeuvre
  // and its probe meet both posts of a slot on one leg (two-slot cell 38 of
  // tuning seed 1, 16 mm apart; cell 104 of generator seed 5, 19 mm); on
  // the tuning and validation runs no passing run had such a pair left.
  for (int a = 0; a < static_cast<int>(contacts.size()); ++a) {
    if (!contacts[a].converged || pair_of[a] >= 0) continue;
    std::vector<int> across;
    for (int b = a + 1; b < static_cast<int>(contacts.size()); ++b) {
      if (contacts[b].converged && oppositeSides(contacts[a].surface_offset_B, contacts[b].surface_offset_B)) {
        across.push_back(b);
      }
    }
    if (const int b = nearest(a, across); b >= 0) pair(a, b);
  }
  DloGraph& graph = port.graph();
  int hook = 0, j_next = 1;
  for (const auto& [first, second] : pairs) {
    for (int k : {first, second}) {
      contacts[k].cls = FeatureClass::kBilateral;
      contacts[k].bilateral_index = k == first ? j_next : j_next + 1;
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
