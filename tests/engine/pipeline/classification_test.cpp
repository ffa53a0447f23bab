// classifyContacts (Algorithm 2's classification at the end of the search):
// a forward and a backward contact within slot_pairing_m of each other are
// the two sides of a slot (B, j = 1, 2), and so are two left unpaired whose
// obstacles lie on opposite sides of the DLO (ours); every other converged
// one stays U.

#include "engine/pipeline/classification.h"

#include "fake_port.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using V = Eigen::Vector3d;

struct Rig {
  Rig() : params(test::defaultParams()), port(scene.graph(params.model)), book(params.estimator) {}

  /// A converged contact met on `leg` at p, with its U point in the graph
  /// (appended before the left gripper). Returns its index in the book.
  int add(const V& p, int leg, bool converged = true, const V& surface_offset = V::Zero()) {
    ContactRecord rec;
    rec.sweep_leg = leg;
    rec.surface_offset_B = surface_offset;
    rec.estimate_B = p;
    rec.converged = converged;
    if (converged) {
      FeaturePoint fp;
      fp.cls = FeatureClass::kUnilateral;
      fp.p_B = p;
      fp.converged = true;
      const auto path = port.graph().pathIndices();
      const DloGraph& g = port.graph();
      rec.point_id = *port.graph().insertBetween(g.points()[path[path.size() - 2]].id,
                                                 g.points()[path.back()].id, fp);
    }
    book.open(rec);
    book.active = -1;
    return static_cast<int>(book.contacts.size()) - 1;
  }
  void classify() {
    TickContext ctx = scene.straight();
    classifyContacts(ctx, params.pipeline.slot_pairing_m, book, port);
  }
  const FeaturePoint& point(int i) { return *port.graph().find(book.contacts[i].point_id); }
  std::vector<std::string> classifiedTexts() const {
    std::vector<std::string> out;
    for (const auto& e : book.events.all()) {
      if (e.kind == K::kClassified) out.push_back(e.text);
    }
    return out;
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
};

TEST(Classification, ForwardAndBackwardContactsWithinPairingAreBilateral) {
  Rig r;
  const V front(0.40, 0.00, 0.03), back(0.42, 0.01, 0.03);  // 22 mm apart, < slot_pairing_m
  const int f = r.add(front, +1), b = r.add(back, -1);
  r.classify();
  EXPECT_EQ(r.book.contacts[f].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[b].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[f].bilateral_index, 1);  // the forward one is j = 1
  EXPECT_EQ(r.book.contacts[b].bilateral_index, 2);
  for (int i : {f, b}) {
    EXPECT_EQ(r.point(i).cls, FeatureClass::kBilateral);
    EXPECT_EQ(r.point(i).bilateral_index, r.book.contacts[i].bilateral_index);
    EXPECT_EQ(r.point(i).constraint_id, 0);
    EXPECT_NEAR(r.point(i).thickness_m, (front - back).norm(), 1e-12);  // t = |p^1 - p^2|
  }
  EXPECT_EQ(r.classifiedTexts(), (std::vector<std::string>{"B j=1", "B j=2"}));
}

TEST(Classification, ContactsFartherApartThanPairingStayUnilateral) {
  Rig r;
  const double d = r.params.pipeline.slot_pairing_m;
  const int f = r.add(V(0.40, 0.00, 0.03), +1), b = r.add(V(0.40 + 1.2 * d, 0.00, 0.03), -1);
  r.classify();
  for (int i : {f, b}) {
    EXPECT_EQ(r.book.contacts[i].cls, FeatureClass::kUnilateral);
    EXPECT_EQ(r.point(i).cls, FeatureClass::kUnilateral);
    EXPECT_EQ(r.point(i).constraint_id, -1);
  }
  EXPECT_EQ(r.classifiedTexts(), (std::vector<std::string>{"U", "U"}));
}

TEST(Classification, PairingDistanceIsHorizontal) {
  Rig r;
  // 10 cm apart in height, 1 cm in the plane: one slot.
  const int f = r.add(V(0.40, 0.00, 0.03), +1), b = r.add(V(0.41, 0.00, 0.13), -1);
  r.classify();
  EXPECT_EQ(r.book.contacts[f].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[b].cls, FeatureClass::kBilateral);
}

TEST(Classification, ContactsMetOnTheSameLegNeverPair) {
  Rig r;
  const int a = r.add(V(0.40, 0.00, 0.03), +1), b = r.add(V(0.41, 0.00, 0.03), +1);
  const int c = r.add(V(0.40, 0.10, 0.03), -1), d = r.add(V(0.41, 0.10, 0.03), -1);
  r.classify();
  for (int i : {a, b, c, d}) EXPECT_EQ(r.book.contacts[i].cls, FeatureClass::kUnilateral) << i;
}

TEST(Classification, ContactsOnOneLegWithObstaclesOnOppositeSidesOfTheDloAreASlot) {
  Rig r;
  const V ahead(0.0025, 0.0, 0.0), behind(-0.0025, 0.0, 0.0);  // a cable radius to each obstacle
  // A slot's posts met on one leg (the two-peg manoeuvre and its probe).
  const int a = r.add(V(0.40, -0.05, 0.03), +1, true, ahead), b = r.add(V(0.415, -0.04, 0.03), +1, true, behind);
  // Two pegs as close, both ahead of the DLO: not a slot.
  const int c = r.add(V(0.40, 0.05, 0.03), +1, true, ahead), d = r.add(V(0.415, 0.06, 0.03), +1, true, ahead);
  r.classify();
  EXPECT_EQ(r.book.contacts[a].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[b].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[a].bilateral_index, 1);
  EXPECT_EQ(r.book.contacts[b].bilateral_index, 2);
  EXPECT_EQ(r.book.contacts[c].cls, FeatureClass::kUnilateral);
  EXPECT_EQ(r.book.contacts[d].cls, FeatureClass::kUnilateral);
}

TEST(Classification, ALegPairComesBeforeOneByItsSides) {
  Rig r;
  const V ahead(0.0025, 0.0, 0.0), behind(-0.0025, 0.0, 0.0);
  const int f = r.add(V(0.40, 0.0, 0.03), +1, true, ahead);
  const int side = r.add(V(0.41, 0.01, 0.03), +1, true, behind);  // opposite f, 14 mm
  const int back = r.add(V(0.405, 0.0, 0.03), -1, true, behind);  // met backward, 5 mm from f
  r.classify();
  EXPECT_EQ(r.book.contacts[f].bilateral_index, 1);
  EXPECT_EQ(r.book.contacts[back].bilateral_index, 2);
  EXPECT_EQ(r.book.contacts[side].cls, FeatureClass::kUnilateral);
}

TEST(Classification, BackwardContactPairsWithTheNearestForwardOne) {
  Rig r;
  const int far = r.add(V(0.37, 0.00, 0.03), +1);   // 30 mm from the backward one
  const int near = r.add(V(0.41, 0.00, 0.03), +1);  // 10 mm
  const int back = r.add(V(0.40, 0.00, 0.03), -1);
  r.classify();
  EXPECT_EQ(r.book.contacts[far].cls, FeatureClass::kUnilateral);
  EXPECT_EQ(r.book.contacts[near].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[back].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[near].bilateral_index, 1);
  EXPECT_EQ(r.book.contacts[back].bilateral_index, 2);
}

TEST(Classification, SecondSlotIsJ3And4) {
  Rig r;
  const int f1 = r.add(V(0.40, -0.05, 0.03), +1), b1 = r.add(V(0.42, -0.05, 0.03), -1);
  const int f2 = r.add(V(0.40, 0.05, 0.03), +1), b2 = r.add(V(0.42, 0.05, 0.03), -1);
  r.classify();
  EXPECT_EQ(r.book.contacts[f1].bilateral_index, 1);
  EXPECT_EQ(r.book.contacts[b1].bilateral_index, 2);
  EXPECT_EQ(r.book.contacts[f2].bilateral_index, 3);
  EXPECT_EQ(r.book.contacts[b2].bilateral_index, 4);
  // The hook's width: w = |p^1 - p^3|.
  EXPECT_NEAR(r.point(f1).width_m, 0.10, 1e-12);
  EXPECT_EQ(countEvents(r.book.events, K::kClassified), 4);
}

TEST(Classification, UnconvergedContactsAreLeftOut) {
  Rig r;
  const int f = r.add(V(0.40, 0.00, 0.03), +1);
  const int b = r.add(V(0.41, 0.00, 0.03), -1, /*converged=*/false);
  r.classify();
  EXPECT_EQ(r.book.contacts[f].cls, FeatureClass::kUnilateral);
  EXPECT_EQ(r.book.contacts[b].cls, FeatureClass::kUnilateral);
  EXPECT_EQ(r.classifiedTexts(), (std::vector<std::string>{"U"}));
}

}  // namespace
}  // namespace capstan::engine
