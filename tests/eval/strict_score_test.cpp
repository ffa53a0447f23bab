// Strict scoring: what the evaluation before it let pass.
#include "eval/strict_score.h"

#include <gtest/gtest.h>

namespace capstan::eval {
namespace {

using engine::FeatureClass;
using V = Eigen::Vector3d;

engine::ContactTruth post(const std::string& obstacle, const std::string& element, V axis, FeatureClass cls, int j = 0) {
  engine::ContactTruth t;
  t.obstacle = obstacle;
  t.element = element;
  t.cls = cls;
  t.bilateral_index = j;
  t.surface_axis_point_B = axis;
  t.surface_radius_m = 0.005;
  return t;
}

engine::GroundTruth twoPegs() {
  engine::GroundTruth g;
  g.valid = true;
  g.cable_radius_m = 0.002;
  g.contacts = {post("peg1", "peg", V(0.44, -0.05, 0), FeatureClass::kUnilateral),
                post("peg2", "peg", V(0.46, 0.05, 0), FeatureClass::kUnilateral)};
  return g;
}

// A graph between grippers with contact points at p (class, converged).
engine::DloGraph graphWith(const std::vector<std::tuple<V, FeatureClass, bool, int>>& pts) {
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  engine::DloGraph g = engine::DloGraph::betweenGrippers({}, V(0.4, -0.14, 0.03), I, V(0.4, 0.14, 0.03), I);
  int lower = g.points().front().id;
  const int upper = g.points().back().id;
  for (const auto& [p, cls, conv, j] : pts) {
    engine::FeaturePoint f;
    f.cls = cls;
    f.p_B = p;
    f.converged = conv;
    f.bilateral_index = j;
    lower = g.insertBetween(lower, upper, f).value();
  }
  return g;
}

const std::vector<std::string> kBoth = {"peg1", "peg2"};
const ContactScorer kNoScores;

TEST(StrictScore, OnePointOfTheRightClassOnEachPegSucceeds) {
  const auto g = graphWith({{V(0.447, -0.05, 0.03), FeatureClass::kUnilateral, true, 0},
                            {V(0.453, 0.05, 0.03), FeatureClass::kUnilateral, true, 0}});
  const RunVerdict v = judgeRun(true, false, "", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_TRUE(v.success);
  EXPECT_TRUE(v.failures.empty());
  ASSERT_EQ(v.elements.size(), 2u);
  EXPECT_TRUE(v.elements[0].matched && v.elements[1].matched);
  EXPECT_NEAR(v.elements[0].distance_m, 0.002, 1e-9);
}

TEST(StrictScore, TwoPointsOnOnePegAreExtraAndTheOtherPegMissed) {
  // The three-peg run that scored "peg 1 right": both U points on peg 1.
  const auto g = graphWith({{V(0.447, -0.05, 0.03), FeatureClass::kUnilateral, true, 0},
                            {V(0.448, -0.052, 0.03), FeatureClass::kUnilateral, true, 0}});
  const RunVerdict v = judgeRun(true, false, "", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_FALSE(v.success);
  EXPECT_TRUE(v.has(FailureMode::kExtra));
  EXPECT_TRUE(v.has(FailureMode::kMissed));
  EXPECT_EQ(v.extra_points, 1);
}

TEST(StrictScore, APointOutsideTheGateIsNotAMatch) {
  const auto g = graphWith({{V(0.447, -0.05, 0.03), FeatureClass::kUnilateral, true, 0},
                            {V(0.46 - 0.005 - 0.013, 0.05, 0.03), FeatureClass::kUnilateral, true, 0}});  // 13 mm off the surface
  const RunVerdict v = judgeRun(true, false, "", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_TRUE(v.has(FailureMode::kMissed));
  EXPECT_TRUE(v.has(FailureMode::kExtra));
}

TEST(StrictScore, AnUnfoundContactIsMissedNeverRight) {
  // No record defaults to a class: an empty graph is two misses.
  const RunVerdict v = judgeRun(true, false, "", kBoth, twoPegs(), graphWith({}), {}, kNoScores);
  EXPECT_FALSE(v.success);
  EXPECT_EQ(std::count_if(v.failures.begin(), v.failures.end(),
                          [](const auto& f) { return f.mode == FailureMode::kMissed; }),
            2);
  EXPECT_FALSE(v.elements[0].matched);
}

TEST(StrictScore, AFixtureClassifiedButNeverEstimatedFailsTheRun) {
  engine::GroundTruth t;
  t.valid = true;
  engine::ContactTruth clamp;
  clamp.obstacle = "fixture1";
  clamp.element = "clamp";
  clamp.cls = FeatureClass::kFullyConstrained;
  clamp.surface_axis_point_B = V(0.45, 0.40, 0.10);
  t.contacts = {clamp};
  // The F point sits where it was guessed and never converged.
  const auto g = graphWith({{V(0.452, 0.402, 0.10), FeatureClass::kFullyConstrained, false, 0}});
  const RunVerdict v = judgeRun(true, false, "", {"fixture1"}, t, g, {}, kNoScores);
  EXPECT_FALSE(v.success);
  EXPECT_TRUE(v.has(FailureMode::kNotConverged));
}

TEST(StrictScore, AWrongClassIsMisclassified) {
  const auto g = graphWith({{V(0.447, -0.05, 0.03), FeatureClass::kBilateral, true, 1},
                            {V(0.453, 0.05, 0.03), FeatureClass::kUnilateral, true, 0}});
  const RunVerdict v = judgeRun(true, false, "", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_TRUE(v.has(FailureMode::kMisclassified));
  EXPECT_FALSE(v.success);
}

TEST(StrictScore, AHooksPointsMustBeJOneToN) {
  engine::GroundTruth t;
  t.valid = true;
  t.contacts = {post("hook1", "post1", V(0.45, -0.011, 0), FeatureClass::kBilateral, 1),
                post("hook1", "post2", V(0.45, 0.011, 0), FeatureClass::kBilateral, 2)};
  const auto good = graphWith({{V(0.45, -0.004, 0.03), FeatureClass::kBilateral, true, 1},
                               {V(0.45, 0.004, 0.03), FeatureClass::kBilateral, true, 2}});
  EXPECT_TRUE(judgeRun(true, false, "", {"hook1"}, t, good, {}, kNoScores).success);
  const auto twice = graphWith({{V(0.45, -0.004, 0.03), FeatureClass::kBilateral, true, 1},
                                {V(0.45, 0.004, 0.03), FeatureClass::kBilateral, true, 1}});
  EXPECT_TRUE(judgeRun(true, false, "", {"hook1"}, t, twice, {}, kNoScores).has(FailureMode::kMisclassified));
}

TEST(StrictScore, AFailedOrTimedOutPipelineFailsWhateverTheGraph) {
  const auto g = graphWith({{V(0.447, -0.05, 0.03), FeatureClass::kUnilateral, true, 0},
                            {V(0.453, 0.05, 0.03), FeatureClass::kUnilateral, true, 0}});
  const RunVerdict failed = judgeRun(false, false, "primitive A failed: tension", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_FALSE(failed.success);
  EXPECT_TRUE(failed.has(FailureMode::kPipelineFailed));
  EXPECT_EQ(failed.failures.front().detail, "primitive A failed: tension");
  const RunVerdict late = judgeRun(false, true, "pipeline did not finish", kBoth, twoPegs(), g, {}, kNoScores);
  EXPECT_TRUE(late.has(FailureMode::kTimedOut));
  EXPECT_FALSE(late.has(FailureMode::kPipelineFailed));
}

}  // namespace
}  // namespace capstan::eval
