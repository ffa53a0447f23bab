// ContactTracker (Algorithm 2's contact step) on synthetic forces: the
// grippers at known poses, each wrist pulled with f_d towards where the DLO
// leaving it next touches (the other gripper or a peg at a known point).

#include "engine/pipeline/contact_tracker.h"

#include "engine/model/tool_compensation.h"

#include "fake_port.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <numbers>

#include <cmath>
#include <utility>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using V = Eigen::Vector3d;

using test::kPeg1;
using test::kPeg2;
const V kOnToPeg2(0.06, 0.0, 0.0);

struct Rig {
  explicit Rig(const Params& p = test::defaultParams(), EstimatorKind kind = EstimatorKind::kTwoSensor)
      : params(p), port(scene.graph(p.model)), book(p.estimator), tracker(p.model, p.estimator, p.pipeline, kind) {}

  /// One tick with the context `make` builds from the scene now.
  template <class F>
  void tick(F make) {
    TickContext c = make();
    c.graph = &port.graph();
    tracker.step(c, mode, book, port);
    scene.advance();
  }
  template <class F>
  void run(int n, F make) {
    for (int k = 0; k < n; ++k) tick(make);
  }
  /// Ticks until an event of kind k appears (at most max); the ticks it took, -1 if none.
  template <class F>
  int runUntil(K k, int max, F make) {
    const int before = countEvents(book.events, k);
    for (int n = 1; n <= max; ++n) {
      tick(make);
      if (countEvents(book.events, k) > before) return n;
    }
    return -1;
  }
  auto peg(const V& p) {
    return [this, p] { return scene.peg(p); };
  }
  auto straight() {
    return [this] { return scene.straight(); };
  }
  auto pegs(const V& p1, const V& p2) {
    return [this, p1, p2] { return scene.pegs(p1, p2); };
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  ContactTracker tracker;
  ContactTracker::Mode mode;
};

// Converges the first contact on kPeg1; returns the ticks it took.
int convergeOnPeg1(Rig& r) { return r.runUntil(K::kConverged, 200, r.peg(kPeg1)); }

TEST(ContactTracker, StraightDloIsNoContact) {
  Rig r;
  r.run(300, r.straight());
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_TRUE(r.book.contacts.empty());
  EXPECT_TRUE(r.book.events.all().empty());
}

TEST(ContactTracker, ContactDetectedWhenAForceLeavesTheGripperLineByContactAngle) {
  const double a = Rig().params.pipeline.contact_angle_rad;
  for (double factor : {0.8, 1.2}) {
    Rig r;
    // A peg at the grippers' midpoint, behind them: each force turns by atan(dx / 0.15).
    const V peg(0.40 - 0.15 * std::tan(factor * a), 0.0, 0.03);
    r.run(5, r.peg(peg));
    EXPECT_EQ(r.tracker.inContact(), factor > 1.0) << "factor " << factor;
    EXPECT_EQ(countEvents(r.book.events, K::kContactDetected), factor > 1.0 ? 1 : 0) << "factor " << factor;
  }
}

TEST(ContactTracker, ContactSideGivesTheLegItIsMetOn) {
  Rig behind, ahead;
  behind.run(3, behind.peg(kPeg1));                    // pushed back (-x): met moving forward
  ahead.run(3, ahead.peg(V(0.43, -0.03, 0.03)));       // pushed forward: met moving backward
  ASSERT_EQ(behind.book.contacts.size(), 1u);
  ASSERT_EQ(ahead.book.contacts.size(), 1u);
  EXPECT_EQ(behind.book.contacts[0].sweep_leg, +1);
  EXPECT_EQ(ahead.book.contacts[0].sweep_leg, -1);
}

TEST(ContactTracker, StaticPegConvergesToAUnilateralPointAtThePeg) {
  Rig r;
  const int ticks = convergeOnPeg1(r);
  const int T_n = r.params.estimator.T_n;
  EXPECT_GT(ticks, T_n);  // accepted only after more than T_n good steps
  EXPECT_LE(ticks, T_n + 10);
  ASSERT_EQ(r.book.active, 0);
  const ContactRecord& rec = r.book.contacts[0];
  EXPECT_TRUE(rec.converged);
  EXPECT_FALSE(rec.fixed);
  const auto u = test::contactPoints(r.port.graph());
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].cls, FeatureClass::kUnilateral);
  EXPECT_EQ(u[0].id, rec.point_id);
  EXPECT_EQ(r.port.graph().indexOf(u[0].id), 1);  // between the grippers
  EXPECT_LT((u[0].p_B - kPeg1).norm(), 1e-3);
  // Refined on a static peg, and published as this tick's converged estimate.
  r.run(200, r.peg(kPeg1));
  EXPECT_LT((r.book.contacts[0].estimate_B - kPeg1).norm(), 1e-3);
  ASSERT_TRUE(r.book.converged_estimate.has_value());
  EXPECT_EQ(r.book.converged_estimate->key, rec.key);
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
}

TEST(ContactTracker, AnEstimateBeyondTheDlosReachIsNotAPoint) {
  // The DLO from the right gripper over kPeg1 to the left one is 306 mm.
  Rig short_dlo;
  short_dlo.tracker.setDloLength(0.28, 0.0);  // reaches 290 mm with the gate's 1 cm
  EXPECT_EQ(short_dlo.runUntil(K::kConverged, 400, short_dlo.peg(kPeg1)), -1);
  EXPECT_TRUE(test::contactPoints(short_dlo.port.graph()).empty());
  ASSERT_EQ(short_dlo.book.active, 0);
  EXPECT_FALSE(short_dlo.book.contacts[0].converged);
  int said = 0;
  for (const PipelineEvent& e : short_dlo.book.events.all()) {
    said += e.text.find("beyond the DLO's reach (a path through it is 306 mm, the DLO reaches 290 mm)") != std::string::npos;
  }
  EXPECT_EQ(said, 1);  // once per contact, however often it converges there again
  Rig long_enough;
  long_enough.tracker.setDloLength(0.30, 0.0);
  EXPECT_GT(convergeOnPeg1(long_enough), 0);
}

TEST(ContactTracker, LeftForceTurningOffTheAcceptedPointIsANewContact) {
  Rig r;
  ASSERT_GT(convergeOnPeg1(r), 0);
  const double W = r.params.estimator.W_s;
  r.run(static_cast<int>(W / r.scene.dt_s) + 10, r.peg(kPeg1));  // past W: no longer two pegs
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
  const V accepted = *r.book.mon.accepted();
  r.scene.moveBy(kOnToPeg2);
  r.tick(r.pegs(kPeg1, kPeg2));
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 1);
  EXPECT_EQ(countEvents(r.book.events, K::kFixed), 1);
  ASSERT_EQ(r.book.contacts.size(), 2u);
  EXPECT_TRUE(r.book.contacts[0].fixed);
  EXPECT_LT((r.book.contacts[0].estimate_B - accepted).norm(), 1e-9);  // fixed where it was accepted
  EXPECT_TRUE(r.port.graph().find(r.book.contacts[0].point_id)->fixed);
  ASSERT_TRUE(r.book.last_fixed.has_value());
  EXPECT_EQ(r.book.active, 1);
  EXPECT_FALSE(r.book.contacts[1].converged);
  EXPECT_EQ(r.book.contacts[1].sweep_leg, r.book.contacts[0].sweep_leg);
  EXPECT_EQ(r.book.chain_side, Arm::kLeft);
  EXPECT_FALSE(r.tracker.twoPegsPending());
}

TEST(ContactTracker, SmallTurnOfTheLeftForceIsNoNewContact) {
  Rig r;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(static_cast<int>(r.params.estimator.W_s / r.scene.dt_s) + 10, r.peg(kPeg1));
  // The left force turned from p_i by half new_contact_angle about the left gripper.
  const double a = 0.5 * r.params.pipeline.new_contact_angle_rad;
  const V off = r.scene.p_L + Eigen::AngleAxisd(a, V::UnitZ()) * (kPeg1 - r.scene.p_L);
  r.run(100, r.pegs(kPeg1, off));
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
  EXPECT_EQ(r.book.contacts.size(), 1u);
  EXPECT_FALSE(r.book.contacts[0].fixed);
}

// The side tests' events: "the new contact bent the right span: ...".
int sideDecisions(const EventLog& log, const std::string& side) {
  int n = 0;
  for (const auto& e : log.all()) n += e.text.find("bent the " + side + " span") != std::string::npos ? 1 : 0;
  return n;
}

// A context builder that moves both grippers at the search's speed along +x
// every tick, the right span pulled towards on_R, the left towards on_L.
auto sweeping(Rig& r, const V& on_R, const V& on_L) {
  return [&r, on_R, on_L] {
    r.scene.moveBy(V(0.006 * r.scene.dt_s, 0.0, 0.0));
    return r.scene.pegs(on_R, on_L);
  };
}

TEST(ContactTracker, TheSpanANewContactBentIsTheOneWhoseLineTurnsOffTheChainsEnd) {
  // A new contact on the left span (kPeg2) or on the right one (between the
  // right gripper and kPeg1), the other span still on kPeg1.
  const V right_peg(0.425, -0.10, 0.03);
  for (Arm side : {Arm::kLeft, Arm::kRight}) {
    const std::string name = side == Arm::kLeft ? "left" : "right";
    Rig r;
    ASSERT_GT(convergeOnPeg1(r), 0);
    r.run(static_cast<int>(r.params.estimator.W_s / r.scene.dt_s) + 10, r.peg(kPeg1));
    const V on_R = side == Arm::kLeft ? kPeg1 : right_peg;
    const V on_L = side == Arm::kLeft ? kPeg2 : kPeg1;
    r.scene.moveBy(kOnToPeg2);
    // (The right span's is the paper's T_c1 jump, once the filter has moved.)
    ASSERT_GT(r.runUntil(K::kNewContact, 2000, sweeping(r, on_R, on_L)), 0) << name;
    // Standing still the lines say nothing of the span: no decision, and
    // the new contact is not estimated meanwhile.
    r.run(250, [&r, on_R, on_L] { return r.scene.pegs(on_R, on_L); });
    EXPECT_EQ(sideDecisions(r.book.events, "left") + sideDecisions(r.book.events, "right"), 0) << name;
    EXPECT_EQ(countEvents(r.book.events, K::kConverged), 1) << name;
    // Moving, the bent span's line turns about the new contact (here by
    // about 1 deg/s off the chain's end).
    r.run(1000, sweeping(r, on_R, on_L));
    EXPECT_EQ(sideDecisions(r.book.events, name), 1) << name;
    EXPECT_EQ(sideDecisions(r.book.events, side == Arm::kLeft ? "right" : "left"), 0) << name;
    EXPECT_EQ(r.book.chain_side, side) << name;
    ASSERT_TRUE(r.book.last_fixed.has_value());
    EXPECT_LT((*r.book.last_fixed - r.book.contacts[0].estimate_B).norm(), 1e-9) << name;
  }
}

TEST(ContactTracker, AChainedContactConvergesBetweenTheFixedOneAndTheGripperOfTheSpanItBent) {
  // The paper's straight spans (EI = 0): the first point then sits on the peg.
  // The DLO's length unknown: the chained contact is where the near wrist's
  // lines cross as the sweep turns them about it, on the left span (kPeg2)
  // or on the right one.
  const V right_peg(0.425, -0.10, 0.03);
  for (Arm side : {Arm::kLeft, Arm::kRight}) {
    const bool left = side == Arm::kLeft;
    Params p = test::defaultParams();
    p.model.bending_stiffness_Nm2 = 0.0;
    Rig r(p);
    ASSERT_GT(convergeOnPeg1(r), 0);
    r.run(static_cast<int>(p.estimator.W_s / r.scene.dt_s) + 10, r.peg(kPeg1));
    r.scene.moveBy(kOnToPeg2);
    const V chained = left ? kPeg2 : right_peg;
    ASSERT_GT(r.runUntil(K::kConverged, 3000, left ? sweeping(r, kPeg1, kPeg2) : sweeping(r, right_peg, kPeg1)), 0);
    ASSERT_EQ(r.book.contacts.size(), 2u);
    EXPECT_EQ(sideDecisions(r.book.events, left ? "left" : "right"), 1);
    EXPECT_LT((r.book.contacts[1].estimate_B - chained).norm(), 1e-3);
    // In the graph in DLO order: R, p1, p2, L on the left; R, p2, p1, L on the right.
    const DloGraph& g = r.port.graph();
    EXPECT_EQ(g.indexOf(r.book.contacts[0].point_id), left ? 1 : 2);
    EXPECT_EQ(g.indexOf(r.book.contacts[1].point_id), left ? 2 : 1);
  }
}

TEST(ContactTracker, AChainedContactIsPlacedByTheNearLinesCrossingNotByTheDlosLength) {
  // The DLO's length known 3 mm long (the operator's tape, the chain's
  // estimates, the wrap on them): where it puts the chained contact on the
  // near line is off by 1 / (1 - cos bend) as much, 7 times at kPeg2's
  // 30 deg. The default estimator waits for the near lines' crossing and
  // converges on the peg; the length's estimator converges where the length
  // puts it (stop 35: on the tuning cells 2 of the 8 chained contacts that
  // converged on the length were 17 and 33 mm off their post).
  const auto converge = [](EstimatorKind kind) {
    Params p = test::defaultParams();
    p.model.bending_stiffness_Nm2 = 0.0;
    Rig r(p, kind);
    EXPECT_GT(convergeOnPeg1(r), 0);
    r.run(static_cast<int>(p.estimator.W_s / r.scene.dt_s) + 10, r.peg(kPeg1));
    r.scene.moveBy(kOnToPeg2);
    // The scene's spans are straight lines to the pegs whatever the
    // grippers do: the length follows their path, 3 mm over it.
    const auto sweep = sweeping(r, kPeg1, kPeg2);
    EXPECT_GT(r.runUntil(K::kConverged, 3000,
                         [&] {
                           const double path = (kPeg1 - r.scene.p_R).norm() + (kPeg2 - kPeg1).norm() +
                                               (r.scene.p_L - kPeg2).norm();
                           r.tracker.setDloLength(path + 0.003, 0.0);
                           return sweep();
                         }),
              0);
    EXPECT_EQ(r.book.contacts.size(), 2u);
    return r.book.contacts.size() == 2 ? (r.book.contacts[1].estimate_B - kPeg2).norm() : 1.0;
  };
  const double crossing = converge(EstimatorKind::kTwoSensor);
  const double length = converge(EstimatorKind::kTwoSensorLength);
  EXPECT_LT(crossing, 1e-3);
  EXPECT_GT(length, 0.01) << "the length's point: " << length;
}

TEST(ContactTracker, AChainedContactsNearLinesAreMovedByTheElasticasOffsetAsTheWristsLinesAre) {
  // A stiff cable (EI 2e-4 N m^2, the generator's stiffest): each straight
  // span misses the contact it leaves by the elastica's offset, which grows
  // with the bend there. As the sweep turns the near span about the chained
  // contact its lines pass kPeg2 further and further beside it, and their
  // crossing moves along them towards the gripper by the offset's growth
  // per radian of turn. Moved back by the offset (the span beyond pulling
  // from the chain's end), they cross on the peg (stop 36: on the tuning
  // cells the chained estimates lay 6 to 9 mm towards the near gripper).
  Params p = test::defaultParams();
  p.model.bending_stiffness_Nm2 = 2e-4;
  Rig r(p);
  const double EI = p.model.bending_stiffness_Nm2;
  // Where a wrist's pull aims: at the contact, less the shift that moves
  // its straight line onto it.
  const auto aim = [&r, EI](const V& grip, const V& contact, const V& beyond) {
    const V f = r.scene.tension_N * (contact - grip).normalized();
    const V f_beyond = r.scene.tension_N * (contact - beyond).normalized();
    return V(contact - elasticaLineShift(EI, f, f_beyond));
  };
  const auto onPeg1 = [&] { return r.scene.ctx(aim(r.scene.p_R, kPeg1, r.scene.p_L), aim(r.scene.p_L, kPeg1, r.scene.p_R)); };
  ASSERT_GT(r.runUntil(K::kConverged, 200, onPeg1), 0);
  r.run(static_cast<int>(p.estimator.W_s / r.scene.dt_s) + 10, onPeg1);
  EXPECT_LT((r.book.contacts[0].estimate_B - kPeg1).norm(), 1e-3);
  r.scene.moveBy(kOnToPeg2);
  const auto sweep = [&] {
    r.scene.moveBy(V(0.006 * r.scene.dt_s, 0.0, 0.0));
    return r.scene.ctx(aim(r.scene.p_R, kPeg1, kPeg2), aim(r.scene.p_L, kPeg2, kPeg1));
  };
  ASSERT_GT(r.runUntil(K::kConverged, 3000, sweep), 0);
  ASSERT_EQ(r.book.contacts.size(), 2u);
  const V miss = r.book.contacts[1].estimate_B - kPeg2;
  EXPECT_LT(miss.norm(), 1e-3) << miss.transpose();
}

// The first contact converged on kPeg1, then a new contact met while the
// left span runs to W, 8 mm across kPeg1, and is pulled on (a post's wrap
// reads as one): returns W.
V newContactBesidePeg1(Rig& r) {
  EXPECT_GT(convergeOnPeg1(r), 0);
  r.run(static_cast<int>(r.params.estimator.W_s / r.scene.dt_s) + 10, r.peg(kPeg1));
  const V w = kPeg1 + 0.008 * (kPeg1 - r.scene.p_L).cross(V::UnitZ()).normalized();
  EXPECT_GT(r.runUntil(K::kNewContact, 500, sweeping(r, kPeg1, w)), 0);
  return w;
}

TEST(ContactTracker, AChainedContactIsTriangulatedFromTheLinesAfterItsSpanTurnedOffTheChainsEnd) {
  // A new contact detected seconds before the DLO meets it (a post's wrap
  // reads as one): meanwhile the left span still runs to just beside the
  // first peg (W, 8 mm across it) and pivots there as the grippers sweep;
  // then it meets a peg on its current line and pivots about that one.
  // The chained estimate is that peg, not a crossing drawn towards W by the
  // lines from before the touch (20 mm off with all of them; the second
  // kept before the turn showed moves it under 2 mm).
  Params p = test::defaultParams();
  p.model.bending_stiffness_Nm2 = 0.0;
  Rig r(p);
  const V w = newContactBesidePeg1(r);
  r.run(750, sweeping(r, kPeg1, w));  // 3 s: no decision, the span still on W
  EXPECT_EQ(sideDecisions(r.book.events, "left"), 0);
  const V touched = r.scene.p_L + 0.09 * (w - r.scene.p_L).normalized();
  ASSERT_GT(r.runUntil(K::kConverged, 3000, sweeping(r, kPeg1, touched)), 0);
  EXPECT_EQ(sideDecisions(r.book.events, "left"), 1);
  ASSERT_EQ(r.book.contacts.size(), 2u);
  EXPECT_LT((r.book.contacts[1].estimate_B - touched).norm(), 3e-3)
      << (r.book.contacts[1].estimate_B - touched).transpose();
}

// The probe's turn (pipeline.probe_fresh_lines): before it the left span's
// lines pivoted about a point 25 mm beside the contact (the DLO still drawn
// round the chain's end), turning less than triangulation_spread; the turn
// then pivots them about the contact, the right span still. Whether the
// span test chose the left span before the turn (`decided`) or decides it
// as the turn goes: with the lines started over the estimate converges on
// the contact; carried on, the earlier lines hold the crossing off it and
// the turn ends unconverged (50 to 57 mm off). The result: converged, and
// the estimate's distance to the contact [m].
std::pair<bool, double> probeTurn(bool restart, bool decided) {
  constexpr double kPi = std::numbers::pi;
  Params p = test::defaultParams();
  p.model.bending_stiffness_Nm2 = 0.0;
  Rig r(p);
  const V w = newContactBesidePeg1(r);
  const V across = (w - kPeg1).normalized();
  const V touched = r.scene.p_L + 0.09 * (w - r.scene.p_L).normalized();
  const V beside = touched + 0.025 * across;
  const V on_R = kPeg1;  // the right span stays on the chain's end
  if (decided) {
    for (int n = 0; n < 3000 && sideDecisions(r.book.events, "left") == 0; ++n) r.tick(sweeping(r, kPeg1, beside));
    EXPECT_EQ(sideDecisions(r.book.events, "left"), 1);
  }
  r.run(250, sweeping(r, on_R, beside));  // 1 s on: undecided, or decided 1 s before
  EXPECT_EQ(sideDecisions(r.book.events, "left"), decided ? 1 : 0);
  EXPECT_EQ(sideDecisions(r.book.events, "right"), 0);
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), 1);  // not yet
  if (restart) r.tracker.restartNearLines(r.book, Arm::kLeft);
  // The left gripper turns 20 deg about the contact in 2 s.
  const V arm = r.scene.p_L - touched;
  const int ticks = 500;
  for (int k = 1; k <= ticks; ++k) {
    const double a = 20.0 * kPi / 180.0 * k / ticks;
    r.scene.p_L = touched + Eigen::AngleAxisd(a, V::UnitZ()) * arm;
    r.tick([&r, &on_R, &touched] { return r.scene.pegs(on_R, touched); });
    if (r.book.contacts.size() > 1 && r.book.contacts[1].converged) break;
  }
  EXPECT_EQ(sideDecisions(r.book.events, "left"), 1);  // the turn decided it, if the sweep had not
  EXPECT_EQ(r.book.contacts.size(), 2u);
  if (r.book.contacts.size() < 2) return {false, 1.0};
  return {r.book.contacts[1].converged, (r.book.contacts[1].estimate_B - touched).norm()};
}

TEST(ContactTracker, AProbeTurnsLinesStartedOverPlaceTheChainedContactWhereTheyPivot) {
  for (bool decided : {true, false}) {
    const auto [fresh_converged, fresh_error_m] = probeTurn(true, decided);
    const auto [mixed_converged, mixed_error_m] = probeTurn(false, decided);
      EXPECT_TRUE(fresh_converged) << decided;
    EXPECT_LT(fresh_error_m, 2e-3) << decided;
    EXPECT_TRUE(!mixed_converged || mixed_error_m > 5e-3) << decided << " " << mixed_error_m;
  }
}

TEST(ContactTracker, SecondContactWithinWWhileSearchingIsTwoPegs) {
  Rig r;
  r.mode.searching = true;
  r.mode.two_pegs_allowed = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.scene.moveBy(kOnToPeg2);  // well within W of the first estimate
  r.tick(r.pegs(kPeg1, kPeg2));
  EXPECT_TRUE(r.tracker.twoPegsPending());
  EXPECT_EQ(countEvents(r.book.events, K::kTwoPegs), 1);
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
  EXPECT_EQ(r.book.contacts.size(), 1u);
  EXPECT_FALSE(r.book.contacts[0].fixed);  // the caller's manoeuvre drops it
  r.tracker.clearTwoPegs();
  EXPECT_FALSE(r.tracker.twoPegsPending());
}

// A hook's two slots met at once: two posts in one line along the DLO, the
// right span on one and the left on the other. With the left gripper still
// and the right moving on, the right line turns about its post and the
// lines' crossing slides along the left line: the left wrist sees no drift,
// the right does, and within W it is two pegs, not a point between them.
TEST(ContactTracker, TwoPostsInOneLineMetAtOnceDriftAlongTheLeftLineAndTheRightWristSeesIt) {
  Rig r;
  r.mode.searching = true;
  r.mode.two_pegs_allowed = true;
  const V a(0.37, -0.05, 0.03), b(0.37, 0.05, 0.03);
  ASSERT_GT(r.runUntil(K::kConverged, 300, r.pegs(a, b)), 0);
  ASSERT_FALSE(r.tracker.twoPegsPending());
  const V crossing0 = r.book.contacts.at(0).estimate_B;
  int ticks = 0;
  for (; ticks < 600 && !r.tracker.twoPegsPending(); ++ticks) {
    r.scene.p_R.x() += 2e-5;  // 5 mm/s
    r.tick(r.pegs(a, b));
  }
  ASSERT_TRUE(r.tracker.twoPegsPending()) << "the crossing moved " << 1e3 * (r.book.contacts.at(0).estimate_B - crossing0).norm() << " mm";
  const std::vector<PipelineEvent>& ev = r.book.events.all();
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const PipelineEvent& e) {
    return e.kind == K::kTwoPegs &&
           e.text.find("the estimate drifted from its first T_n values, seen from the right wrist") != std::string::npos;
  }));
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
  EXPECT_TRUE(std::none_of(r.book.contacts.begin(), r.book.contacts.end(), [](const ContactRecord& c) { return c.fixed; }));
}

// The left wrist's line runs to p_i from where its torque puts it, 8 mm
// above the TCP (the DLO's bending moment in the fingers): seen from the
// TCP, in 3D, the pull points over new_contact_angle (1.5 deg) off p_i, but
// the line eq. (5) uses passes p_i exactly. No new contact and no two pegs:
// the turn is measured in the board's plane from the line's own point.
TEST(ContactTracker, ALineThroughPiFromWhereTheTorquePutsItIsNoSecondContact) {
  Rig r;
  r.mode.searching = true;
  r.mode.two_pegs_allowed = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  const V delta(0.0, 0.0, 0.008);
  const auto offset_left = [&r, delta] {
    TickContext c = r.scene.peg(kPeg1);
    const V o = r.scene.p_L + delta;
    c.f_L_B = r.scene.tension_N * (kPeg1 - o).normalized() - r.scene.halfWeight(kPeg1 - o);
    c.tau_L_B = delta.cross(c.f_L_B);
    return c;
  };
  const TickContext c = offset_left();
  const double from_tcp = std::acos((kPeg1 - r.scene.p_L).normalized().dot((kPeg1 - r.scene.p_L - delta).normalized()));
  ASSERT_GT(from_tcp, 1.5 * r.params.pipeline.new_contact_angle_rad);
  ASSERT_GT(c.tau_L_B.norm(), 0.01);
  r.run(50, offset_left);
  EXPECT_FALSE(r.tracker.twoPegsPending());
  EXPECT_EQ(countEvents(r.book.events, K::kTwoPegs), 0);
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 0);
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_LT((r.book.contacts[0].estimate_B - kPeg1).norm(), 0.005);
}

TEST(ContactTracker, SecondContactWithinWOnceTheManoeuvreWasMadeIsANewContact) {
  Rig r;
  r.mode.searching = true;
  r.mode.two_pegs_allowed = false;  // made on this leg already
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.scene.moveBy(kOnToPeg2);
  // The monitor's T_c2 jump may come first (its event is logged, nothing
  // pending); the left span's turn is the new contact a tick later.
  r.run(3, r.pegs(kPeg1, kPeg2));
  EXPECT_FALSE(r.tracker.twoPegsPending());
  EXPECT_EQ(countEvents(r.book.events, K::kNewContact), 1);
  EXPECT_TRUE(r.book.contacts[0].fixed);
}

TEST(ContactTracker, ReleaseAfterReleaseTicksFixesTheConvergedContact) {
  Rig r;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(50, r.peg(kPeg1));
  const int release = r.params.pipeline.release_ticks;
  r.run(release, r.straight());
  EXPECT_TRUE(r.tracker.inContact());
  EXPECT_EQ(countEvents(r.book.events, K::kContactLost), 0);
  r.tick(r.straight());  // quiet for more than release_ticks
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_EQ(countEvents(r.book.events, K::kContactLost), 1);
  ASSERT_GE(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].fixed);
  EXPECT_LT((r.book.contacts[0].estimate_B - kPeg1).norm(), 1e-3);
  EXPECT_EQ(r.book.active, -1);
  EXPECT_FALSE(r.book.last_fixed.has_value());
  EXPECT_EQ(test::contactPoints(r.port.graph()).size(), 1u);
}

TEST(ContactTracker, ADloHangingSlackThroughALegHasLeftItsContacts) {
  // The sweep reversed on peg 1 (fixed, the tracker awaiting release); the
  // DLO then hangs slack for seconds and comes taut again bent on another
  // peg, never lined up between (mixed cell 0 of generator seed 1). That
  // bend is a new contact. (On the code before stop 35 nothing was
  // detected: the DLO never lined up, so peg 1 was never released.)
  Rig r;
  r.mode.searching = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(50, r.peg(kPeg1));
  r.book.fixActive(r.scene.peg(kPeg1), r.port, "sweep reversed");
  r.book.endChain();
  r.tracker.leaveContact();
  r.tracker.awaitRelease(true);
  r.mode.leg = -1;
  const int detected = countEvents(r.book.events, K::kContactDetected);
  // A dip of tension (0.5 s) is no release: bent on the other peg after it,
  // nothing is detected.
  const double tension = r.scene.tension_N;
  const V other(0.43, 0.02, 0.03);
  r.scene.tension_N = 0.05;
  r.run(125, r.peg(other));
  r.scene.tension_N = tension;
  r.run(100, r.peg(other));
  EXPECT_EQ(countEvents(r.book.events, K::kContactDetected), detected);
  // Slack for 2 s: released, and the bend when taut again is a contact.
  r.scene.tension_N = 0.05;
  r.run(500, r.peg(other));
  r.scene.tension_N = tension;
  r.run(50, r.peg(other));
  EXPECT_EQ(countEvents(r.book.events, K::kContactDetected), detected + 1);
  EXPECT_TRUE(r.tracker.inContact());
  ASSERT_GE(r.book.active, 0);
  EXPECT_EQ(r.book.contacts[r.book.active].sweep_leg, -1);
  int said = 0;
  for (const PipelineEvent& e : r.book.events.all()) said += e.text.find("hung slack") != std::string::npos;
  EXPECT_EQ(said, 1);
}

// A contact met on peg 1 (3 ticks); then both spans hang slack (0.05 N,
// under half f_d) with their pulls pointing at another place (where a
// slack DLO sags, not where it bends). With pipeline.estimate_when_taut
// the estimate waits, and converges on peg 1 once the spans are taut
// again. Without it the slack ticks, each weighed by its small pull,
// counted towards T_n: it converged during the slack.
TEST(ContactTracker, ASlackSpansLinesDoNotUpdateTheEstimate) {
  const V other(0.43, 0.02, 0.03);
  for (const bool when_taut : {true, false}) {
    SCOPED_TRACE(when_taut);
    Params p = test::defaultParams();
    ASSERT_TRUE(p.pipeline.estimate_when_taut);
    p.pipeline.estimate_when_taut = when_taut;
    Rig r(p);
    r.run(3, r.peg(kPeg1));
    ASSERT_TRUE(r.tracker.inContact());
    ASSERT_EQ(countEvents(r.book.events, K::kConverged), 0);
    const double tension = r.scene.tension_N;
    r.scene.tension_N = 0.05;
    r.run(150, r.peg(other));
    EXPECT_EQ(countEvents(r.book.events, K::kConverged), when_taut ? 0 : 1);
    if (when_taut) {
      r.scene.tension_N = tension;
      const int ticks = r.runUntil(K::kConverged, 200, r.peg(kPeg1));
      EXPECT_GT(ticks, 0);
      EXPECT_GT(3 + ticks, r.params.estimator.T_n);  // the taut ticks alone count
      ASSERT_GE(r.book.active, 0);
      EXPECT_LT((r.book.contacts[r.book.active].estimate_B - kPeg1).norm(), 1e-3);
    }
  }
}

TEST(ContactTracker, ReleaseBeforeConvergenceDropsTheRecord) {
  // A touch shorter than T_n ticks, then the DLO straight again: nothing to
  // keep. (Fails today: the filter runs on through the release count on the
  // gripper-gripper line and converges onto it, 30 mm from the peg, and the
  // release fixes that point.)
  Rig r;
  r.run(10, r.peg(kPeg1));
  ASSERT_EQ(r.book.contacts.size(), 1u);
  r.run(r.params.pipeline.release_ticks + 1, r.straight());
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), 0);
  EXPECT_TRUE(r.book.contacts.empty());
  EXPECT_TRUE(test::contactPoints(r.port.graph()).empty());
}

TEST(ContactTracker, ReleaseWithinWWhileSearchingIsNotTwoPegs) {
  // The DLO leaves a converged contact (both forces back on the gripper
  // line) within W of its estimate during a search leg. (Fails today: the
  // left force no longer points at p_i, which the tracker takes for a second
  // contact within W, and the pipeline would drop p_i for the two-peg
  // manoeuvre; after W the same is a spurious "new contact on the right span".)
  Rig r;
  r.mode.searching = true;
  r.mode.two_pegs_allowed = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(50, r.peg(kPeg1));
  r.run(r.params.pipeline.release_ticks + 1, r.straight());
  EXPECT_FALSE(r.tracker.twoPegsPending());
  EXPECT_EQ(countEvents(r.book.events, K::kTwoPegs), 0);
  EXPECT_EQ(countEvents(r.book.events, K::kContactLost), 1);
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].fixed);
}

TEST(ContactTracker, AwaitReleaseHoldsOffANewContactUntilTheDloLeftIt) {
  Rig r;
  r.tracker.awaitRelease(true);
  r.run(100, r.peg(kPeg1));
  EXPECT_FALSE(r.tracker.inContact());
  r.run(r.params.pipeline.release_ticks + 1, r.straight());
  r.run(3, r.peg(kPeg1));
  EXPECT_TRUE(r.tracker.inContact());
  EXPECT_EQ(countEvents(r.book.events, K::kContactDetected), 1);
}

TEST(ContactTracker, SameContactMetAgainIsNotANewPoint) {
  Rig r;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(r.params.pipeline.release_ticks + 1, r.straight());
  ASSERT_FALSE(r.tracker.inContact());
  ASSERT_GT(r.runUntil(K::kContactDetected, 5, r.peg(kPeg1)), 0);
  r.run(100, r.peg(kPeg1));
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), 1);
  EXPECT_EQ(r.book.active, -1);
  EXPECT_EQ(test::contactPoints(r.port.graph()).size(), 1u);
}

// The DLO back on peg 1 after "the same contact again", searching: no
// record in hand, each wrist's line watched against peg 1.
void backOnPeg1(Rig& r) {
  r.mode.searching = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(r.params.pipeline.release_ticks + 1, r.straight());
  ASSERT_GT(r.runUntil(K::kContactDetected, 5, r.peg(kPeg1)), 0);
  r.run(100, r.peg(kPeg1));
  ASSERT_EQ(r.book.active, -1);
  ASSERT_TRUE(r.tracker.inContact());
}

TEST(ContactTracker, AContactOnASpanOffAKnownOneIsChainedFromIt) {
  Rig r;
  backOnPeg1(r);
  const V peg1_estimate = r.book.contacts[0].estimate_B;
  // The left span now runs to peg 2 (5 deg off peg 1 from the left
  // gripper), the right one still to peg 1.
  ASSERT_GT(r.runUntil(K::kContactDetected, 200, r.pegs(kPeg1, kPeg2)), 0);
  ASSERT_GE(r.book.active, 0);
  const ContactRecord& rec = r.book.contacts[r.book.active];
  EXPECT_TRUE(rec.off_known);
  EXPECT_EQ(r.book.chain_side, Arm::kLeft);
  ASSERT_TRUE(r.book.last_fixed);
  EXPECT_TRUE(r.book.last_fixed->isApprox(peg1_estimate));
  EXPECT_NE(r.book.events.all().back().text.find("bent the left span off the known contact"), std::string::npos);
}

TEST(ContactTracker, ALineTurningUnderTwiceTheNewContactAngleOffAKnownOneIsNoContact) {
  Rig r;
  backOnPeg1(r);
  // The left line turns 1.6 new-contact angles about the left gripper (the
  // most a wrapped post's tangent turns, and then some): no contact.
  const double a = 1.6 * r.params.pipeline.new_contact_angle_rad;
  const V to1 = kPeg1 - r.scene.p_L;
  const V turned = Eigen::AngleAxisd(a, V::UnitZ()) * to1;
  const int before = countEvents(r.book.events, K::kContactDetected);
  r.run(300, [&] { return r.scene.pegs(kPeg1, r.scene.p_L + turned); });
  EXPECT_EQ(countEvents(r.book.events, K::kContactDetected), before);
  EXPECT_EQ(r.book.active, -1);
}

// A contact met off the known ones that converges within 2 T_c1 of its
// chain's end is that contact round its wrap: dropped as the same contact,
// not estimated again and again, and the watch goes on.
TEST(ContactTracker, AContactMetOffAKnownOneConvergingWithinTwoTc1OfItIsTheSameContact) {
  // The length's estimator: standing still, the default one waits for the
  // near lines to turn (the rule tested is the same for both).
  Rig r(test::defaultParams(), EstimatorKind::kTwoSensorLength);
  const V near = kPeg1 + V(0.025, 0.02, 0.0);  // 32 mm from peg 1, its line 7.7 deg off it
  // The DLO's length as it lies: the chained estimate (the length's point) lands on `near`.
  r.tracker.setDloLength((kPeg1 - r.scene.p_R).norm() + (near - kPeg1).norm() + (r.scene.p_L - near).norm(), 0.0);
  backOnPeg1(r);
  ASSERT_GT(r.runUntil(K::kContactDetected, 200, r.pegs(kPeg1, near)), 0);
  ASSERT_GE(r.book.active, 0);
  ASSERT_TRUE(r.book.contacts[r.book.active].off_known);
  bool dropped = false;
  for (int k = 0; k < 600 && !dropped; ++k) {
    r.tick(r.pegs(kPeg1, near));
    for (const PipelineEvent& e : r.book.events.all()) dropped = dropped || e.text.find("round its wrap") != std::string::npos;
  }
  ASSERT_TRUE(dropped);
  EXPECT_EQ(r.book.active, -1);
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), 1);  // peg 1's only
  int again = 0;
  for (const PipelineEvent& e : r.book.events.all()) again += e.text.find("estimated again") != std::string::npos;
  EXPECT_EQ(again, 0);
}

// At a leg's end, a span whose line passes its chain's end by more than
// twice new_contact_angle and T_c1 / 2 holds a contact met while another was in hand:
// opened as a chained contact on that span, for the probe.
void fixedOnPeg1(Rig& r) {
  r.tracker.setDloLength(0.40, 0.0);  // the probe's guess needs it
  r.mode.searching = true;
  ASSERT_GT(convergeOnPeg1(r), 0);
  r.run(20, r.peg(kPeg1));
  TickContext c = r.scene.peg(kPeg1);
  c.graph = &r.port.graph();
  r.book.fixActive(c, r.port, "test");
  ASSERT_EQ(r.book.active, -1);
  ASSERT_TRUE(r.book.chain_end_L && r.book.chain_end_R);
  ASSERT_TRUE(r.tracker.inContact());
}

TickContext turnedOff(const Rig& r, const V& end, double left_rad, double right_rad) {
  const V to_L = Eigen::AngleAxisd(left_rad, V::UnitZ()) * (end - r.scene.p_L);
  const V to_R = Eigen::AngleAxisd(right_rad, V::UnitZ()) * (end - r.scene.p_R);
  return r.scene.ctx(r.scene.p_R + to_R, r.scene.p_L + to_L);
}

TEST(ContactTracker, ALineOffItsChainsEndAsTheLegEndsOpensAChainedContactOnThatSpan) {
  Rig r;
  fixedOnPeg1(r);
  const V end = *r.book.chain_end_L;
  // The left line 8 deg off peg 1 (more than 1 cm across at 25 cm), the right on it.
  const double a = 8.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(r.tracker.openBentSpan(turnedOff(r, end, a, 0.0), r.book, +1));
  ASSERT_GE(r.book.active, 0);
  const ContactRecord& rec = r.book.contacts[r.book.active];
  EXPECT_TRUE(rec.off_known);
  EXPECT_FALSE(rec.converged);
  EXPECT_EQ(r.book.chain_side, Arm::kLeft);
  ASSERT_TRUE(r.book.last_fixed);
  EXPECT_TRUE(r.book.last_fixed->isApprox(end));
  EXPECT_TRUE(r.tracker.chainedPending(r.book));
  EXPECT_EQ(r.tracker.pendingSpan(r.book), Arm::kLeft);
  EXPECT_NE(r.book.events.all().back().text.find("left wrist's line passes the chain's end"), std::string::npos);
}

TEST(ContactTracker, NoSpanOffItsChainsEndOrBothIsNoContactAtTheLegsEnd) {
  const double a = 8.0 * std::numbers::pi / 180.0;
  for (const auto& [left, right] : {std::pair{0.0, 0.0}, std::pair{a, -a}, std::pair{0.03, 0.0}}) {
    Rig r;
    fixedOnPeg1(r);
    const V end = *r.book.chain_end_L;
    // On it, both off (no span to tell), or passing it within T_c1 / 2.
    EXPECT_FALSE(r.tracker.openBentSpan(turnedOff(r, end, left, right), r.book, +1)) << left << " " << right;
    EXPECT_EQ(r.book.active, -1);
  }
}

// A bent line that runs within T_c1 / 4 of another contact in the graph lies
// on it (no new contact); one passing it by 9 mm does not (a hook's other
// post, 18 mm from the post the span then lay on, two-slot cell 42 of
// generator seed 18, was passed at 8.8 mm and 2.9 deg).
TEST(ContactTracker, ABentLineIsOnAnotherKnownContactOnlyWithinAQuarterOfTc1OfIt) {
  const double a = 8.0 * std::numbers::pi / 180.0;
  for (const double across_m : {0.003, 0.009}) {
    Rig r;
    fixedOnPeg1(r);
    const V end = *r.book.chain_end_L;
    const V dir = (Eigen::AngleAxisd(a, V::UnitZ()) * (end - r.scene.p_L)).normalized();
    ContactRecord other;
    other.key = 99;
    other.converged = true;
    other.estimate_B = r.scene.p_L + 0.17 * dir + across_m * V::UnitZ().cross(dir);
    r.book.contacts.push_back(other);
    EXPECT_EQ(r.tracker.openBentSpan(turnedOff(r, end, a, 0.0), r.book, +1), across_m > 0.005) << across_m;
  }
}

// As a leg ends, a line turned off every known contact by more than
// new_contact_angle (1.5 deg) but not as far as the bent test's is a span
// turning off them (the search goes on to see it); it changes nothing.
TEST(ContactTracker, ALineTurnedOffItsKnownContactsAsTheLegEndsIsASpanTurningOffThem) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Rig r;
  fixedOnPeg1(r);
  const V end = *r.book.chain_end_L;
  double angle = 0.0;
  const auto turning = r.tracker.spanTurningOff(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, &angle);
  ASSERT_EQ(turning, Arm::kLeft);
  EXPECT_NEAR(angle, 2.5 * kDeg, 0.1 * kDeg);
  EXPECT_FALSE(r.tracker.openBentSpan(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, +1));  // not bent that far
  EXPECT_EQ(r.tracker.spanTurningOff(turnedOff(r, end, 0.0, -2.5 * kDeg), r.book, &angle), Arm::kRight);
  // On the chain's end, or within new_contact_angle of it: none.
  EXPECT_FALSE(r.tracker.spanTurningOff(turnedOff(r, end, 0.0, 0.0), r.book, &angle));
  EXPECT_FALSE(r.tracker.spanTurningOff(turnedOff(r, end, 1.0 * kDeg, 0.0), r.book, &angle));
  EXPECT_EQ(r.book.active, -1);
  // A line running to another converged contact ahead is on it, not off.
  ContactRecord other;
  other.key = 99;
  other.converged = true;
  other.estimate_B = r.scene.p_L + 0.7 * (Eigen::AngleAxisd(2.5 * kDeg, V::UnitZ()) * (end - r.scene.p_L));
  r.book.contacts.push_back(other);
  EXPECT_FALSE(r.tracker.spanTurningOff(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, &angle));
  // So is one near the gripper 3 mm off the line, at a larger angle (3.4
  // deg) than the chain's end's: every known contact is tested, not the
  // one at the smallest angle.
  r.book.contacts.back().estimate_B = r.scene.p_L + 0.05 * (Eigen::AngleAxisd(2.5 * kDeg, V::UnitZ()) * (end - r.scene.p_L)).normalized() +
                                      0.003 * V::UnitZ().cross((end - r.scene.p_L).normalized());
  EXPECT_FALSE(r.tracker.spanTurningOff(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, &angle));
  // Without the DLO's length the bent test could open nothing: none.
  r.book.contacts.pop_back();
  ASSERT_TRUE(r.tracker.spanTurningOff(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, &angle));
  r.tracker.setDloLength(0.0, 0.0);
  EXPECT_FALSE(r.tracker.spanTurningOff(turnedOff(r, end, 2.5 * kDeg, 0.0), r.book, &angle));
}

TEST(ContactTracker, AnEstimateBehindAGripperIsNotAPoint) {
  // Both lines pass through q, 3 cm beyond the left gripper: the right
  // wrist pulls towards it, the left one away from it (as two lines leaning
  // on two contacts can cross). The DLO leaves a gripper along its pull, so
  // no contact of its span lies behind it: estimated again, said once.
  Rig r;
  const V q(0.43, 0.18, 0.03);
  const V away = 2.0 * r.scene.p_L - q;
  EXPECT_EQ(r.runUntil(K::kConverged, 400, [&] { return r.scene.ctx(q, away); }), -1);
  EXPECT_TRUE(test::contactPoints(r.port.graph()).empty());
  ASSERT_EQ(r.book.active, 0);
  EXPECT_FALSE(r.book.contacts[0].converged);
  EXPECT_TRUE(r.tracker.behindGripperSeen());
  int said = 0;
  for (const PipelineEvent& e : r.book.events.all()) said += e.text.find("behind the left gripper") != std::string::npos;
  EXPECT_EQ(said, 1);
  // The same pulls, both towards q ahead of each gripper, converge there.
  Rig ahead;
  const V p(0.43, 0.0, 0.03);
  EXPECT_GT(ahead.runUntil(K::kConverged, 400, ahead.peg(p)), 0);
  EXPECT_FALSE(ahead.tracker.behindGripperSeen());
}

}  // namespace
}  // namespace capstan::engine
