// The Section VI pipeline end to end on the simulated cell, sized for CI:
// configurations 1 (two pegs), 3 (a two-peg hook) and 4 (a fixture), two
// experiments each.
#include "engine/config/params.h"
#include "eval/paper_figures.h"
#include "sim/pipeline_run.h"
#include "sim/scenario_generator.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <numbers>
#include <utility>

namespace capstan::sim {
namespace {

// These end-to-end runs keep the paper's configurations as a regression
// with the engine told the world exactly (Knowledge::kPerfect) in an ideal
// world (no sensor drift, no EGM delays or joint lag: makeIdealWorld), the
// ablation `eval --perfect-knowledge --ideal-world`, not a result; the
// benchmark's figures with the operator's knowledge in the world as stated
// are eval's (docs/measurements.md).
Scenario paperCell(const char* config) {
  Scenario sc = loadScenario(scenarioPath(config));
  makeIdealWorld(sc);
  return sc;
}

// The paper's simulated figure of a configuration's contact [mm].
Eigen::Vector3d paper(const char* config, int contact) { return *eval::paperSimulatedErrorMm(config, contact); }

// A run's failures, each "mode: detail; " (for a failed expectation's message).
std::string failuresOf(const runner::RunResult& r) {
  std::string why;
  for (const auto& f : r.verdict.failures) why += std::string(eval::toString(f.mode)) + ": " + f.detail + "; ";
  return why;
}

// How many of a run's events say `what` (and begin with `prefix`).
long eventsSaying(const runner::RunResult& r, const char* what, const char* prefix = "") {
  return std::count_if(r.events.begin(), r.events.end(), [&](const auto& e) {
    return e.text.rfind(prefix, 0) == 0 && e.text.find(what) != std::string::npos;
  });
}

// One run of the two-sensor pipeline, seed 1, with the operator's knowledge.
runner::RunResult operatorRun(const Scenario& sc, const engine::Params& params) {
  return runPipeline(sc, params, 1u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kOperator);
}

// The cell run with the production parameters, then with `turn_off`
// applied to them (a switch off): {on, off}. With `stop45`, both runs
// leave the wrists' drift unfollowed (pipeline.drift_tau_s 0): the cells
// chosen before stop 46 for a run that showed a mechanism go another way
// with it (a bias a few mN off moves a trajectory), and the test is of the
// mechanism, on the run that showed it.
template <class F>
std::pair<runner::RunResult, runner::RunResult> runOnAndOff(const Scenario& sc, F turn_off, bool stop45 = false) {
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  if (stop45) params.pipeline.drift_tau_s = 0.0;
  runner::RunResult on = operatorRun(sc, params);
  turn_off(params.pipeline);
  return {std::move(on), operatorRun(sc, params)};
}


struct Case {
  std::string config;
  std::vector<Eigen::Vector3d> bound_mm;  // per contact: the largest mean |error| per axis we accept
};

class PipelineEndToEnd : public ::testing::TestWithParam<Case> {};

TEST_P(PipelineEndToEnd, ClassifiesAndLocalisesEveryContact) {
  const Case c = GetParam();
  const Scenario sc = paperCell(c.config.c_str());
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  // Told the world exactly there is nothing to re-zero; and where perfect
  // knowledge says no cable hangs beyond a grasp a fixture holds, the slack
  // cable to the fixture does hang at the start, and the tare would take its
  // weight for a bias (configuration 4: z 0.1 -> 7.5 mm). The tare is tested
  // with the operator's knowledge below.
  params.pipeline.tare_s = 0.0;
  for (unsigned seed : {1u, 2u}) {
    const runner::RunResult r = runPipeline(sc, params, seed, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
    ASSERT_TRUE(r.pipeline_ok) << c.config << " seed " << seed << ": " << r.failure;
    ASSERT_EQ(r.contacts.size(), c.bound_mm.size());
    for (size_t k = 0; k < r.contacts.size(); ++k) {
      const eval::ScoredContact& sc_k = r.contacts[k];
      SCOPED_TRACE(c.config + " seed " + std::to_string(seed) + " " + sc_k.obstacle + "/" + sc_k.element);
      EXPECT_EQ(sc_k.classified, std::string(engine::toString(sc_k.true_class)));
      EXPECT_TRUE(sc_k.converged);
      const Eigen::Vector3d err_mm = sc_k.mean_abs_error_m * 1e3;
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(err_mm[a], 0.0);
        EXPECT_LE(err_mm[a], c.bound_mm[k][a]) << "axis " << a;
      }
    }
  }
}

// Every mean error axis within 1.5 times the paper's simulated figure
// (METHOD.md 8) on seeds 1 and 2. Measured (README "The pipeline"):
// configuration 1 peg 1 [0.60 0.63 0.10] and [0.59 0.69 0.10], peg 2 [0.30
// 2.05 0.09] and [0.26 1.96 0.08] (paper [0.6 1.0 0.4], [2.1 2.3 0.2]);
// configuration 3's four posts 0.2 to 1.05 mm (post 2's x 0.66 to 0.68
// against the paper's 0.9); configuration 4 about [0.3 0.8 0.25]. Before the
// 15 mm chain, the elastica's line shift and the hold, peg 2 was 5.7 mm off
// in y and configuration 3's post 2 1.4 mm in x, above these bounds.
INSTANTIATE_TEST_SUITE_P(
    Configurations, PipelineEndToEnd,
    ::testing::Values(Case{"config1", {1.5 * paper("config1", 1), 1.5 * paper("config1", 2)}},
                      Case{"config3", {1.5 * paper("config3", 1), 1.5 * paper("config3", 2), 1.5 * paper("config3", 3),
                                       1.5 * paper("config3", 4)}},
                      Case{"config4", {1.5 * paper("config4", 1)}}),
    [](const auto& param_info) { return param_info.param.config; });

// With what an operator knows (calibration residuals, data-sheet cable) in
// the world as stated (drift, EGM delays, lag), strict scoring: each
// contact exactly once, of its class, within 10 mm of its surface. Before
// the wrists' tare, the chained-estimate tests and the turn-back's re-arm,
// 6 of the 25 runs of `eval` succeeded (configurations 1 and 3 none); now 25.
TEST(PipelineEndToEnd, WithTheOperatorsKnowledgeEveryContactIsFoundOnceAndWithinTheBound) {
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  for (const char* config : {"config1", "config3", "config4"}) {
    const Scenario sc = loadScenario(scenarioPath(config));
    const runner::RunResult r = runPipeline(sc, params, 2u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kOperator);
    EXPECT_TRUE(r.verdict.success) << config << ": " << failuresOf(r);
    bool tared = false;
    for (const auto& e : r.events) tared = tared || (e.kind == engine::PipelineEvent::Kind::kTared && e.text.find("re-zeroed") != std::string::npos);
    EXPECT_TRUE(tared) << config << ": the wrists were not re-zeroed";
  }
}

// Configuration 1 with the chained contact's propagated force from the DLO's
// length alone (kTwoSensorLength, the default before the near lines'
// crossing): eq. (5) then updates only while its two lines cross at 20 deg
// or more, and the DLO bends by only 18 to 20 deg at peg 2. Over seeds 1 to
// 5 peg 2 converges in 3 runs, 2.6 to 3.0 mm off in x and 2.9 to 3.8 in y,
// against the crossing's 0.2 to 0.3 and 1.9 to 2.1 in every run (README
// "The pipeline"). On seeds 1 and 2, run both ways: peg 1 is the same,
// and the length's peg 2 either never converges or is worse, over twice in
// x and in all (its error's norm). It was worse in y too until A's tension
// feed-forward (stop 33): seed 1's length then gives 2.6 2.1 1.0 mm, the
// crossing 0.5 2.6 0.3 (seed 2: 4.4 5.7 0.3 against 0.4 2.5 0.3).
TEST(PipelineEndToEnd, LengthOnlyPropagationLocatesTheChainedPegWorseOrNotAtAll) {
  const Scenario sc = paperCell("config1");
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  for (unsigned seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const runner::RunResult len = runPipeline(sc, params, seed, engine::EstimatorKind::kTwoSensorLength, "", 150.0, Knowledge::kPerfect);
    const runner::RunResult tri = runPipeline(sc, params, seed, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
    ASSERT_TRUE(len.pipeline_ok) << len.failure;
    ASSERT_TRUE(tri.pipeline_ok) << tri.failure;
    ASSERT_EQ(len.contacts.size(), 2u);
    ASSERT_EQ(tri.contacts.size(), 2u);
    EXPECT_EQ(len.contacts[0].classified, "U");
    EXPECT_LT((len.contacts[0].mean_abs_error_m - tri.contacts[0].mean_abs_error_m).norm(), 1e-4);
    ASSERT_TRUE(tri.contacts[1].converged);
    if (len.contacts[1].converged) {
      EXPECT_GT(len.contacts[1].mean_abs_error_m.x(), 2.0 * tri.contacts[1].mean_abs_error_m.x());
      EXPECT_GT(len.contacts[1].mean_abs_error_m.norm(), tri.contacts[1].mean_abs_error_m.norm());
      std::printf("seed %u peg 2: length %.1f %.1f %.1f mm, crossing %.1f %.1f %.1f mm\n", seed,
                  1e3 * len.contacts[1].mean_abs_error_m.x(), 1e3 * len.contacts[1].mean_abs_error_m.y(),
                  1e3 * len.contacts[1].mean_abs_error_m.z(), 1e3 * tri.contacts[1].mean_abs_error_m.x(),
                  1e3 * tri.contacts[1].mean_abs_error_m.y(), 1e3 * tri.contacts[1].mean_abs_error_m.z());
    } else {
      EXPECT_EQ(len.contacts[1].classified, "none");
    }
  }
}

// Configuration 1 with Algorithm 3's motion (pipeline.motion: route): the
// left arm aligns with peg 1 (E), moves towards it (B) and circles it (C)
// until the DLO meets peg 2; back to the recovery pose, peg 1 fixed, and peg 2
// estimated through the propagated force when the search meets it again, then
// circled up to theta_max and back. Peg 2 meets 1.5 times the paper's 2.1
// mm in x, not its 2.3 in y (3.7 to 4.7 on seeds 1 to 5, against about 2.0
// with motion: search: with route the pipeline propagates by the DLO's
// length), and z reaches 0.45 (paper 0.2). These bounds hold what we
// measure, so a regression still fails (README "The pipeline").
TEST(PipelineEndToEnd, RoutingAroundPegOneMeetsPegTwoAndLocatesIt) {
  const Scenario sc = paperCell("config1");
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  params.pipeline.motion = engine::PipelineParams::Motion::kRoute;
  for (unsigned seed : {1u, 2u}) {
    // With route the pipeline propagates by the DLO's length (the near lines
    // pass beside a contact C wraps the DLO round): either kind is the same.
    const runner::RunResult r = runPipeline(sc, params, seed, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
    SCOPED_TRACE("seed " + std::to_string(seed));
    ASSERT_TRUE(r.pipeline_ok) << r.failure;
    ASSERT_EQ(r.contacts.size(), 2u);
    const auto has = [&](engine::PipelineEvent::Kind k, const std::string& text) {
      return std::any_of(r.events.begin(), r.events.end(),
                         [&](const auto& e) { return e.kind == k && e.text.find(text) != std::string::npos; });
    };
    using K = engine::PipelineEvent::Kind;
    EXPECT_TRUE(has(K::kRecovery, "new contact while routing"));
    EXPECT_TRUE(has(K::kRecovery, "theta_max circled"));
    EXPECT_TRUE(has(K::kFixed, "(new contact)"));
    const std::vector<Eigen::Vector3d> bound_mm = {1.5 * paper("config1", 1),
                                                   Eigen::Vector3d(1.5 * paper("config1", 2).x(), 5.0, 0.6)};
    for (size_t k = 0; k < 2; ++k) {
      const eval::ScoredContact& c = r.contacts[k];
      SCOPED_TRACE(c.obstacle);
      EXPECT_EQ(c.classified, "U");
      EXPECT_TRUE(c.converged);
      const Eigen::Vector3d err_mm = c.mean_abs_error_m * 1e3;
      for (int a = 0; a < 3; ++a) EXPECT_LE(err_mm[a], bound_mm[k][a]) << "axis " << a;
    }
  }
}

// Routing about a post of a slot wraps the DLO round it without a new
// contact: the left wrist's force turns off p_i, and only the T_c1 jump may
// call it new (Algorithm 3, line 18). With our turned-force test on, the
// wrap gave extra points and post 2 was classified U in 4 of 5 runs.
TEST(PipelineEndToEnd, RoutingInASlotKeepsItsTwoBilateralPoints) {
  const Scenario sc = paperCell("config2");
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  params.pipeline.motion = engine::PipelineParams::Motion::kRoute;
  const runner::RunResult r = runPipeline(sc, params, 2u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
  ASSERT_TRUE(r.pipeline_ok) << r.failure;
  ASSERT_EQ(r.contacts.size(), 2u);
  for (const eval::ScoredContact& c : r.contacts) {
    SCOPED_TRACE(c.element);
    EXPECT_EQ(c.classified, "B");
    EXPECT_TRUE(c.converged);
  }
  EXPECT_TRUE(std::any_of(r.events.begin(), r.events.end(), [](const auto& e) {
    return e.kind == engine::PipelineEvent::Kind::kRecovery && e.text.find("theta_max circled") != std::string::npos;
  }));
}

// Configuration 2's hook: the search leg goes on for 14 s after a post's
// estimate converged and bends the DLO from about 8 to 58 deg over it; the
// straight spans' lines then pass up to 3 mm beside the contact. Each point
// holds once the bend has grown by hold_bend (12 deg), at the mean of its
// estimates since convergence: on seed 1 its x error falls from 1.70 and
// 1.69 mm (hold_bend at 180 deg, the paper's estimator: never held; the
// elastica's line shift on in both) to 0.67 and 0.67 (paper 1.1 and 2.4),
// and the point fixed in the graph is the one held.
// Mixed cell 33 of generator seed 21 (a hook, and past it a peg on the
// right span), with the operator's knowledge: the peg is met near the leg's
// end and probed. The turn's own lines place it (pipeline.probe_fresh_lines):
// the probe converges and every contact is found. Carried on, the lines
// from before the turn still ran round the hook, the estimate crept towards
// the peg through the whole turn and never converged, and the peg was
// missed (stop 40's code on this cell).
TEST(PipelineEndToEnd, TheProbesOwnLinesLocateAPegMetPastAHookAtTheLegsEnd) {
  const Scenario sc = generateCell(CellFamily::kMixed, 21, 33);
  ASSERT_TRUE(engine::loadParams(engine::defaultParamsPath()).pipeline.probe_fresh_lines);
  const auto probeEnds = [](const runner::RunResult& r, const char* what) { return eventsSaying(r, what, "probe: "); };
  const auto [fresh, mixed] = runOnAndOff(sc, [](engine::PipelineParams& p) { p.probe_fresh_lines = false; }, true);
  EXPECT_TRUE(fresh.verdict.success) << failuresOf(fresh);
  EXPECT_EQ(probeEnds(fresh, "into the probe"), 1);
  EXPECT_EQ(probeEnds(fresh, "did not converge"), 0);
  EXPECT_FALSE(mixed.verdict.success);
  EXPECT_EQ(probeEnds(mixed, "into the probe"), 0);
  EXPECT_EQ(probeEnds(mixed, "did not converge"), 1);
}

// Pegs cell 21 of generator seed 25, with the operator's knowledge: the
// forward leg's "new contact" past the first peg is that peg round its
// wrap, and the probe's turn carries the right gripper out to the end of
// its reach (x 581 mm), where it stops following C at 15 deg of the 20.
// With the stall check the turn ends 2 s later, the left span's turn
// follows, and the backward leg finds the second peg, behind the start;
// without it the turn waited for the time budget and the peg was missed
// (stop 44's code on this cell).
TEST(PipelineEndToEnd, AProbeTurnWhoseArmStopsAtItsReachEndsAndTheSearchGoesOn) {
  const Scenario sc = generateCell(CellFamily::kPegs, 25, 21);
  ASSERT_GT(engine::loadParams(engine::defaultParamsPath()).pipeline.probe_stall_s, 0.0);
  const auto saying = [](const runner::RunResult& r, const char* what) { return eventsSaying(r, what); };
  const auto [stall, wait] = runOnAndOff(sc, [](engine::PipelineParams& p) { p.probe_stall_s = 0.0; }, true);
  EXPECT_TRUE(stall.verdict.success) << failuresOf(stall);
  EXPECT_EQ(saying(stall, "no longer follows C"), 1);
  EXPECT_EQ(saying(stall, "time budget"), 0);
  EXPECT_FALSE(wait.verdict.success);
  EXPECT_EQ(saying(wait, "no longer follows C"), 0);
  EXPECT_EQ(saying(wait, "used in probe"), 1);
}

TEST(PipelineEndToEnd, APointHoldsOnceTheDloWrapsIt) {
  const Scenario sc = paperCell("config2");
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const runner::RunResult held = runPipeline(sc, params, 1u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
  params.estimator.hold_bend_rad = std::numbers::pi;
  const runner::RunResult never = runPipeline(sc, params, 1u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
  ASSERT_TRUE(held.pipeline_ok) << held.failure;
  ASSERT_TRUE(never.pipeline_ok) << never.failure;
  using K = engine::PipelineEvent::Kind;
  const auto count = [](const runner::RunResult& r, K k) {
    return std::count_if(r.events.begin(), r.events.end(), [k](const auto& e) { return e.kind == k; });
  };
  EXPECT_EQ(count(held, K::kHeld), 2);  // one per post
  EXPECT_EQ(count(never, K::kHeld), 0);
  // The point fixed in the graph is the one held, not the estimator's drift.
  const auto position = [](const std::string& text) { return text.substr(text.find('['), text.find(']') - text.find('[') + 1); };
  for (const auto& h : held.events) {
    if (h.kind != K::kHeld) continue;
    const auto f = std::find_if(held.events.begin(), held.events.end(),
                                [&](const auto& e) { return e.kind == K::kFixed && e.point_id == h.point_id; });
    ASSERT_NE(f, held.events.end()) << h.text;
    EXPECT_EQ(position(f->text), position(h.text));
  }
  ASSERT_EQ(held.contacts.size(), 2u);
  ASSERT_EQ(never.contacts.size(), 2u);
  // The graph says which points held.
  const auto heldPoints = [](const runner::RunResult& r) {
    int n = 0;
    for (const auto& p : YAML::Load(r.graph_json)["points"]) n += p["held"] && p["held"].as<bool>() ? 1 : 0;
    return n;
  };
  EXPECT_EQ(heldPoints(held), 2);
  EXPECT_EQ(heldPoints(never), 0);
  const double paper_x_mm[2] = {1.1, 2.4};
  for (size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(held.contacts[k].element);
    EXPECT_EQ(held.contacts[k].classified, "B");
    const double x_held = held.contacts[k].mean_abs_error_m.x() * 1e3;
    const double x_never = never.contacts[k].mean_abs_error_m.x() * 1e3;
    EXPECT_LE(x_held, paper_x_mm[k]);
    EXPECT_LT(x_held, 0.6 * x_never);
  }
}

// Configuration 3 meets the front (back) posts of both slots at once: the
// two-peg check fires on each leg, the manoeuvre moves the arms, and the graph
// ends with the hook's four B points, each with its thickness and width.
TEST(PipelineEndToEnd, TwoPegHookGivesFourBilateralPointsWithThicknessAndWidth) {
  const Scenario sc = paperCell("config3");
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const runner::RunResult r = runPipeline(sc, params, 3u, engine::EstimatorKind::kTwoSensor, "", 150.0, Knowledge::kPerfect);
  ASSERT_TRUE(r.pipeline_ok) << r.failure;
  using K = engine::PipelineEvent::Kind;
  const auto count = [&](K k) {
    return std::count_if(r.events.begin(), r.events.end(), [k](const auto& e) { return e.kind == k; });
  };
  EXPECT_EQ(count(K::kTwoPegs), 2);  // forward and backward leg
  const YAML::Node graph = YAML::Load(r.graph_json);
  int bilateral = 0;
  std::vector<int> js;
  for (const auto& p : graph["points"]) {
    if (p["class"].as<std::string>() != "B") continue;
    ++bilateral;
    js.push_back(p["j"].as<int>());
    // t: the slot's 24 mm less the 6 mm DLO; w: the 60 mm between the slots.
    EXPECT_NEAR(p["thickness_m"].as<double>(), 0.018, 0.004);
    EXPECT_NEAR(p["width_m"].as<double>(), 0.060, 0.015);
  }
  EXPECT_EQ(bilateral, 4);
  std::sort(js.begin(), js.end());
  EXPECT_EQ(js, (std::vector<int>{1, 2, 3, 4}));
}

}  // namespace
}  // namespace capstan::sim
