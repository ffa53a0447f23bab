// The scenario loader: the five shipped configurations load with the numbers
// of their files, and every kind of bad file becomes one ConfigError naming
// the file, the dotted field and the offending value (never a crash, never a
// silent default).
#include "sim/scenario.h"

#include "engine/config/params.h"
#include "sim/scenario_generator.h"

#include "engine/io/config_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace capstan::sim {
namespace {

using engine::ConfigError;
using engine::FeatureClass;
using Type = ObstacleSpec::Type;

std::string fileText(const std::string& config) {
  std::ifstream in(scenarioPath(config));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `text` with its one occurrence of `from` replaced by `to`; fails the test
/// if `from` is not there exactly once (the edit must not silently miss).
std::string edit(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the scenario text";
  if (at == std::string::npos) return text;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' occurs more than once";
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

/// The ConfigError parsing `text` throws; fails the test if it parses or
/// throws anything else.
ConfigError parseError(const std::string& text) {
  try {
    parseScenario(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a different exception: " << e.what();
    return ConfigError("", "", "");
  }
  ADD_FAILURE() << "parsed without an error";
  return ConfigError("", "", "");
}

/// Asserts that the error names the file, the field, and every given word of
/// the message (the offending value among them), on one line.
void expectNames(const ConfigError& e, const std::string& field, const std::vector<std::string>& words) {
  const std::string what = e.what();
  EXPECT_EQ(e.file(), "bad.yaml") << what;
  EXPECT_EQ(e.field(), field) << what;
  EXPECT_EQ(what.rfind("bad.yaml: ", 0), 0u) << what;
  if (!field.empty()) {
    EXPECT_NE(what.find("'" + field + "'"), std::string::npos) << what;
  }
  for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' not in: " << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << "more than one line: " << what;
}

// ---------------------------------------------------------------- good files

TEST(Scenario, LoadsConfiguration1TwoUnilateralPegs) {
  const Scenario s = loadScenario(scenarioPath("config1"));
  EXPECT_EQ(s.name, "config1");
  EXPECT_EQ(s.file, scenarioPath("config1"));
  EXPECT_EQ(s.seed, 1u);
  EXPECT_DOUBLE_EQ(s.cable.length_m, 0.30);
  EXPECT_DOUBLE_EQ(s.cable.diameter_m, 0.004);
  EXPECT_DOUBLE_EQ(s.cable.segment_length_m, 0.015);
  EXPECT_DOUBLE_EQ(s.grasp_right_s_m, 0.0);
  EXPECT_DOUBLE_EQ(s.grasp_left_s_m, 0.30);
  EXPECT_TRUE(s.start_right_tcp_B_m.isApprox(Eigen::Vector3d(0.40, -0.14, 0.15)));
  EXPECT_TRUE(s.start_left_tcp_B_m.isApprox(Eigen::Vector3d(0.40, 0.14, 0.15)));
  EXPECT_TRUE(s.sensor.force_bias_N.isApprox(Eigen::Vector3d(0.05, -0.03, 0.02)));
  EXPECT_DOUBLE_EQ(s.sensor.tool_mass_kg, 0.25);
  EXPECT_DOUBLE_EQ(s.sim.physics_hz, 1000.0);
  EXPECT_DOUBLE_EQ(s.sim.control_hz, 250.0);
  EXPECT_TRUE(s.sim.exact_solver);
  EXPECT_DOUBLE_EQ(s.pull_drop_m, 0.12);
  EXPECT_DOUBLE_EQ(s.pull_push_m, 0.10);
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[0].type, Type::kPeg);
  EXPECT_EQ(s.obstacles[1].type, Type::kPeg);
  EXPECT_EQ(s.obstacles[0].name, "peg1");
  EXPECT_TRUE(s.obstacles[1].xy_m.isApprox(Eigen::Vector2d(0.46, 0.05)));
  EXPECT_DOUBLE_EQ(s.obstacles[0].radius_m, 0.005);
  EXPECT_DOUBLE_EQ(s.obstacles[0].height_m, 0.06);
  ASSERT_EQ(s.expected.size(), 2u);
  for (const auto& e : s.expected) {
    EXPECT_EQ(e.cls, FeatureClass::kUnilateral);
    EXPECT_EQ(e.points, 1);
  }
  EXPECT_EQ(s.expected[1].obstacle, "peg2");
}

TEST(Scenario, LoadsConfiguration2OnePegHook) {
  const Scenario s = loadScenario(scenarioPath("config2"));
  EXPECT_EQ(s.seed, 2u);
  EXPECT_DOUBLE_EQ(s.cable.length_m, 0.40);
  EXPECT_DOUBLE_EQ(s.grasp_left_s_m, 0.40);
  EXPECT_DOUBLE_EQ(s.pull_push_m, 0.03);
  ASSERT_EQ(s.obstacles.size(), 1u);
  const ObstacleSpec& h = s.obstacles[0];
  EXPECT_EQ(h.type, Type::kHook);
  EXPECT_EQ(h.posts, 2);
  EXPECT_DOUBLE_EQ(h.gap_m, 0.012);
  EXPECT_DOUBLE_EQ(h.width_m, 0.0);
  EXPECT_NEAR(h.slot_yaw_rad, std::numbers::pi / 2, 1e-12);
  ASSERT_EQ(s.expected.size(), 1u);
  EXPECT_EQ(s.expected[0].cls, FeatureClass::kBilateral);
  EXPECT_EQ(s.expected[0].points, 2);
}

TEST(Scenario, LoadsConfiguration3TwoPegHook) {
  const Scenario s = loadScenario(scenarioPath("config3"));
  EXPECT_EQ(s.seed, 3u);
  EXPECT_DOUBLE_EQ(s.cable.length_m, 0.30);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].type, Type::kHook);
  EXPECT_EQ(s.obstacles[0].posts, 4);
  EXPECT_DOUBLE_EQ(s.obstacles[0].width_m, 0.06);
  // Two 24 mm slots on one line along the DLO (README "Scenarios").
  EXPECT_DOUBLE_EQ(s.obstacles[0].gap_m, 0.024);
  EXPECT_NEAR(s.obstacles[0].slot_yaw_rad, std::numbers::pi / 2, 1e-12);
  ASSERT_EQ(s.expected.size(), 1u);
  EXPECT_EQ(s.expected[0].cls, FeatureClass::kBilateral);
  EXPECT_EQ(s.expected[0].points, 4);
}

TEST(Scenario, LoadsConfiguration4FixtureAtTheCableEnd) {
  const Scenario s = loadScenario(scenarioPath("config4"));
  EXPECT_EQ(s.seed, 4u);
  EXPECT_DOUBLE_EQ(s.cable.length_m, 1.00);
  EXPECT_DOUBLE_EQ(s.cable.axial_stiffness_N, 5000.0);
  EXPECT_DOUBLE_EQ(s.cable.segment_length_m, 0.025);
  EXPECT_DOUBLE_EQ(s.grasp_right_s_m, 0.20);
  EXPECT_DOUBLE_EQ(s.grasp_left_s_m, 0.70);
  EXPECT_DOUBLE_EQ(s.pull_drop_m, 0.0);
  ASSERT_EQ(s.obstacles.size(), 1u);
  const ObstacleSpec& f = s.obstacles[0];
  EXPECT_EQ(f.type, Type::kFixture);
  EXPECT_FALSE(f.clamps_start);
  EXPECT_TRUE(f.clamp_B_m.isApprox(Eigen::Vector3d(0.45, 0.40, 0.10)));
  ASSERT_EQ(s.expected.size(), 1u);
  EXPECT_EQ(s.expected[0].cls, FeatureClass::kFullyConstrained);
  EXPECT_EQ(s.expected[0].points, 1);
}

TEST(Scenario, LoadsConfiguration5FixtureAtTheCableStart) {
  const Scenario s = loadScenario(scenarioPath("config5"));
  EXPECT_EQ(s.seed, 5u);
  EXPECT_DOUBLE_EQ(s.cable.length_m, 1.00);
  EXPECT_DOUBLE_EQ(s.grasp_right_s_m, 0.30);
  EXPECT_DOUBLE_EQ(s.grasp_left_s_m, 0.80);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].type, Type::kFixture);
  EXPECT_TRUE(s.obstacles[0].clamps_start);
  EXPECT_TRUE(s.obstacles[0].clamp_B_m.isApprox(Eigen::Vector3d(0.45, -0.38, 0.10)));
  ASSERT_EQ(s.expected.size(), 1u);
  EXPECT_EQ(s.expected[0].cls, FeatureClass::kFullyConstrained);
}

TEST(Scenario, ParsesTheFileTextLikeTheFile) {
  const Scenario a = loadScenario(scenarioPath("config4"));
  const Scenario b = parseScenario(fileText("config4"), "bad.yaml");
  EXPECT_EQ(b.file, "bad.yaml");
  EXPECT_EQ(a.cable.length_m, b.cable.length_m);
  EXPECT_EQ(a.obstacles[0].clamp_B_m, b.obstacles[0].clamp_B_m);
}

// ----------------------------------------------------------------- bad files

TEST(Scenario, RejectsAMissingField) {
  const auto e = parseError(edit(fileText("config1"), "  length_m: 0.30\n", ""));
  expectNames(e, "cable.length_m", {"missing"});
}

TEST(Scenario, RejectsAMisspelledField) {
  // The typo leaves the real field missing, reported with the likely typo.
  const auto e = parseError(edit(fileText("config1"), "  length_m: 0.30", "  lenght_m: 0.30"));
  expectNames(e, "cable.length_m", {"missing", "cable.lenght_m"});
}

TEST(Scenario, RejectsAnUnknownField) {
  const auto e = parseError(edit(fileText("config1"), "  length_m: 0.30", "  length_m: 0.30\n  lenght_m: 0.31"));
  expectNames(e, "cable.lenght_m", {"unknown field", "'0.31'"});
}

TEST(Scenario, RejectsAnUnknownObstacleType) {
  const auto e = parseError(edit(fileText("config1"), "{type: peg, name: peg2", "{type: pole, name: peg2"));
  expectNames(e, "obstacles[1].type", {"'pole'", "peg, hook, fixture"});
}

TEST(Scenario, RejectsANegativeLength) {
  const auto e = parseError(edit(fileText("config1"), "length_m: 0.30", "length_m: -0.30"));
  expectNames(e, "cable.length_m", {"-0.3", "> 0"});
}

TEST(Scenario, RejectsANonNumericValue) {
  const auto e = parseError(edit(fileText("config1"), "axial_stiffness_N: 800", "axial_stiffness_N: 800N"));
  expectNames(e, "cable.axial_stiffness_N", {"'800N'", "number"});
}

TEST(Scenario, RejectsAGraspBeyondTheCable) {
  const auto e = parseError(edit(fileText("config1"), "left_s_m: 0.30", "left_s_m: 0.35"));
  expectNames(e, "grasp.left_s_m", {"0.35", "beyond"});
}

TEST(Scenario, RejectsAStartOutsideTheWorkspace) {
  const auto e =
      parseError(edit(fileText("config1"), "right_tcp_m: [0.40, -0.14, 0.15]", "right_tcp_m: [0.80, -0.14, 0.15]"));
  expectNames(e, "start.right_tcp_m", {"[0.8, -0.14, 0.15]", "outside the workspace"});
}

TEST(Scenario, RejectsAFixtureFartherFromItsGripperThanTheCable) {
  // The left TCP is at [0.40, 0.20, 0.25] and holds 0.30 m of cable before
  // the clamped end: a clamp 0.39 m away cannot be reached.
  const auto e = parseError(
      edit(fileText("config4"), "position_m: [0.45, 0.40, 0.10]", "position_m: [0.65, 0.42, 0.05]"));
  expectNames(e, "obstacles[0].position_m", {"[0.65, 0.42, 0.05]", "farther"});
}

TEST(Scenario, RejectsAHookWithThreePosts) {
  const std::string peg = "{type: peg, name: peg1, position_m: [0.44, -0.05], radius_m: 0.005, height_m: 0.06}";
  const std::string hook =
      "{type: hook, name: peg1, position_m: [0.44, -0.05], radius_m: 0.005, height_m: 0.06, posts: 2, gap_m: 0.012, "
      "slot_yaw_deg: 90}";
  const std::string text = edit(edit(fileText("config1"), peg, hook), "{obstacle: peg1, class: U, points: 1}",
                                "{obstacle: peg1, class: B, points: 2}");
  EXPECT_EQ(parseScenario(text, "bad.yaml").obstacles[0].posts, 2);  // the edit itself is valid
  const auto e = parseError(edit(text, "posts: 2", "posts: 3"));
  expectNames(e, "obstacles[0].posts", {"3", "2 or 4"});
}

TEST(Scenario, RejectsADuplicateObstacleName) {
  const auto e = parseError(edit(fileText("config1"), "name: peg2", "name: peg1"));
  expectNames(e, "obstacles[1].name", {"'peg1'", "twice"});
}

TEST(Scenario, RejectsAnExpectedContactNamingNoObstacle) {
  const auto e = parseError(edit(fileText("config1"), "{obstacle: peg2,", "{obstacle: peg3,"));
  expectNames(e, "expected[1].obstacle", {"'peg3'", "no obstacle"});
}

TEST(Scenario, RejectsAPhysicsRateThatIsNoMultipleOfTheControlRate) {
  const auto e = parseError(edit(fileText("config1"), "physics_hz: 1000", "physics_hz: 900"));
  expectNames(e, "sim.physics_hz", {"900", "multiple"});
}

TEST(Scenario, RejectsBrokenYaml) {
  // Line 17 of config1.yaml: an unclosed flow sequence.
  const auto e =
      parseError(edit(fileText("config1"), "right_tcp_m: [0.40, -0.14, 0.15]", "right_tcp_m: [0.40, -0.14, 0.15"));
  expectNames(e, "", {"not valid YAML", "line"});
}

TEST(Scenario, RejectsANonexistentFile) {
  const std::string file = scenarioPath("no_such_config");
  try {
    loadScenario(file);
    FAIL() << "loaded a nonexistent file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
}

TEST(Scenario, ASingleCharacterMutationNeverCrashesOrThrowsAnotherType) {
  const std::string original = fileText("config1");
  ASSERT_FALSE(original.empty());
  const std::string alphabet = "0123456789.-+eE :,[]{}#\"'&*!|>%@?~\n\tabcxyz_\x7f\xc3";
  std::mt19937 rng(20240611u);
  std::uniform_int_distribution<size_t> where(0, original.size() - 1);
  std::uniform_int_distribution<size_t> which(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> kind(0, 2);
  int rejected = 0;
  for (int i = 0; i < 200; ++i) {
    std::string text = original;
    const size_t at = where(rng);
    const char c = alphabet[which(rng)];
    const int k = kind(rng);
    if (k == 0) text[at] = c;
    else if (k == 1) text.insert(at, 1, c);
    else text.erase(at, 1);
    const std::string what = std::string(k == 0 ? "replace" : k == 1 ? "insert" : "delete") + " at " +
                             std::to_string(at) + " with char " + std::to_string(static_cast<unsigned char>(c));
    try {
      parseScenario(text, "bad.yaml");
    } catch (const ConfigError& e) {
      ++rejected;
      EXPECT_EQ(std::string(e.what()).rfind("bad.yaml: ", 0), 0u) << what << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": threw " << typeid(e).name() << ": " << e.what();
    } catch (...) {
      ADD_FAILURE() << what << ": threw a non-std exception";
    }
  }
  EXPECT_GT(rejected, 20) << "too few mutations were rejected to exercise the errors";
}

TEST(Scenario, RejectsARepeatedKey) {
  const auto e = parseError(edit(fileText("config1"), "  length_m: 0.30", "  length_m: 0.30\n  length_m: 0.50"));
  expectNames(e, "cable.length_m", {"twice"});
}

TEST(Scenario, RejectsExpectationsThatContradictTheObstacle) {
  auto e = parseError(edit(fileText("config1"), "{obstacle: peg2, class: U, points: 1}", "{obstacle: peg2, class: F, points: 1}"));
  expectNames(e, "expected[1].class", {"'F'", "peg2"});
  e = parseError(edit(fileText("config1"), "{obstacle: peg2, class: U, points: 1}", "{obstacle: peg2, class: U, points: 7}"));
  expectNames(e, "expected[1].points", {"7"});
  e = parseError(edit(fileText("config1"), "{obstacle: peg2, class: U, points: 1}", "{obstacle: peg1, class: U, points: 1}"));
  expectNames(e, "expected[1].obstacle", {"'peg1'", "twice"});
}

TEST(Scenario, RejectsASensorFasterThanThePhysics) {
  const auto e = parseError(edit(fileText("config1"), "rate_hz: 1000", "rate_hz: 2000"));
  expectNames(e, "sensor.rate_hz", {"2000"});
}

TEST(Scenario, RejectsAnObstacleReachingOutOfTheWorkspace) {
  const auto e = parseError(edit(fileText("config1"), "radius_m: 0.005, height_m: 0.06}\n  - {type: peg, name: peg2",
                                 "radius_m: 5.0, height_m: 0.06}\n  - {type: peg, name: peg2"));
  expectNames(e, "obstacles[0].radius_m", {"outside the workspace"});
}

// The world's imperfections: stated in the scenario (optional `arms:` and
// sensor drift fields), realistic defaults when absent, bad values named.
TEST(Scenario, TheArmsResponseAndTheSensorDriftHaveDefaultsAndAreRead) {
  const Scenario d = parseScenario(fileText("config1"), "config1.yaml");
  EXPECT_EQ(d.arms.feedback_delay_cycles, 1);
  EXPECT_EQ(d.arms.command_delay_cycles, 1);
  EXPECT_DOUBLE_EQ(d.arms.joint_lag_s, 0.02);
  EXPECT_DOUBLE_EQ(d.sensor.force_drift_N_per_sqrt_s, 0.0005);
  const std::string text = edit(edit(fileText("config1"), "\nsim:", "\narms: {feedback_delay_cycles: 2, command_delay_cycles: 0, joint_lag_s: 0.05}\nsim:"),
                                "  tool_com_m: [0.0, 0.0, 0.05]", "  tool_com_m: [0.0, 0.0, 0.05]\n  force_drift_N_per_sqrt_s: 0.002");
  const Scenario s = parseScenario(text, "config1.yaml");
  EXPECT_EQ(s.arms.feedback_delay_cycles, 2);
  EXPECT_EQ(s.arms.command_delay_cycles, 0);
  EXPECT_DOUBLE_EQ(s.arms.joint_lag_s, 0.05);
  EXPECT_DOUBLE_EQ(s.sensor.force_drift_N_per_sqrt_s, 0.002);
  EXPECT_DOUBLE_EQ(s.sensor.torque_drift_Nm_per_sqrt_s, 0.00001) << "the one not given keeps its default";
  Scenario ideal = s;
  makeIdealWorld(ideal);
  EXPECT_EQ(ideal.arms.feedback_delay_cycles + ideal.arms.command_delay_cycles, 0);
  EXPECT_EQ(ideal.arms.joint_lag_s + ideal.sensor.force_drift_N_per_sqrt_s + ideal.sensor.torque_drift_Nm_per_sqrt_s, 0.0);
}

TEST(Scenario, RejectsANegativeDelayAnUnknownArmsFieldAndANegativeDrift) {
  const std::string base = fileText("config1");
  expectNames(parseError(edit(base, "\nsim:", "\narms: {feedback_delay_cycles: -1, command_delay_cycles: 1, joint_lag_s: 0.02}\nsim:")),
              "arms.feedback_delay_cycles", {"-1"});
  expectNames(parseError(edit(base, "\nsim:", "\narms: {feedback_delay_cycles: 1, command_delay_cycles: 1, joint_lag_s: 0.02, lag: 3}\nsim:")),
              "arms.lag", {"unknown field"});
  expectNames(parseError(edit(base, "\nsim:", "\narms: {feedback_delay_cycles: 1, command_delay_cycles: 1}\nsim:")),
              "arms.joint_lag_s", {"missing"});
  expectNames(parseError(edit(base, "  tool_com_m: [0.0, 0.0, 0.05]", "  tool_com_m: [0.0, 0.0, 0.05]\n  force_drift_N_per_sqrt_s: -0.1")),
              "sensor.force_drift_N_per_sqrt_s", {"-0.1"});
}

// A hook's slot the cable cannot be lowered into is no slot: the screen
// drops the cell before any motion, saying why (generator seed 29's mixed
// cell 67: 8.1 mm between the posts, turned 30 deg off the cable's line,
// is 5.2 mm across its path; the cable is 6.7 mm thick and lay on the
// posts' tops). Turned along the cable's line the same slot is 8.1 mm
// wide: the cable goes in and the screen's motion touches both posts.
TEST(GeneratedCells, TheScreenDropsAHookSlotNarrowerThanTheCableAcrossItsPath) {
  Scenario sc = generateCell(CellFamily::kMixed, 29, 67);
  ASSERT_EQ(sc.obstacles[0].type, Type::kHook);
  ScreenResult r = screenCell(sc, engine::defaultParamsPath());
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.why, "hook1: its slot is 5.2 mm wide across the cable's path, the cable 6.7 mm thick");
  sc.obstacles[0].slot_yaw_rad = 0.5 * std::numbers::pi;
  r = screenCell(sc, engine::defaultParamsPath());
  EXPECT_TRUE(r.passed) << r.why;
}

}  // namespace
}  // namespace capstan::sim
