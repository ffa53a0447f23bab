#include "engine/config/params.h"
#include "engine/io/config_error.h"

#include <numbers>
#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>

namespace capstan::engine {
namespace {

std::string defaultText() {
  std::ifstream in(defaultParamsPath());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the first line matching `key:` within the text.
std::string withLine(const std::string& text, const std::string& key, const std::string& line) {
  return std::regex_replace(text, std::regex("\\n  " + key + ":[^\\n]*"), "\n  " + line,
                            std::regex_constants::format_first_only);
}

void expectError(const std::string& text, const std::vector<std::string>& parts) {
  try {
    parseParams(text, "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg << " lacks " << p;
  }
}

TEST(Params, DefaultFileHasTheFig6Values) {
  const Params p = loadParams(defaultParamsPath());
  // Fig. 6 in SI (the file holds the paper's mm numbers).
  EXPECT_DOUBLE_EQ(p.estimator.sigma_N2m, 0.05e-3);
  EXPECT_DOUBLE_EQ(p.estimator.q_m2, 1e-4 * 1e-6);
  EXPECT_DOUBLE_EQ(p.estimator.eps_m2, 10.0 * 1e-6);
  EXPECT_DOUBLE_EQ(p.estimator.T_v_m2, 4.0 * 1e-6);
  EXPECT_EQ(p.estimator.T_n, 30);
  EXPECT_DOUBLE_EQ(p.estimator.T_p_m, 0.005);
  EXPECT_DOUBLE_EQ(p.estimator.T_c1_m, 0.020);
  EXPECT_DOUBLE_EQ(p.estimator.T_c2_m, 0.015);
  EXPECT_DOUBLE_EQ(p.estimator.W_s, 3.0);
  EXPECT_NEAR(p.pipeline.theta_max_rad, std::numbers::pi / 3.0, 1e-12);
  EXPECT_NEAR(p.pipeline.alpha_max_rad, std::numbers::pi / 36.0, 1e-12);
  EXPECT_NEAR(p.pipeline.theta_d_rad, std::numbers::pi / 9.0, 1e-12);
}

TEST(Params, RoundTripsThroughYaml) {
  const Params p = loadParams(defaultParamsPath());
  const Params q = parseParams(toYamlString(p), "roundtrip");
  EXPECT_DOUBLE_EQ(q.estimator.sigma_N2m, p.estimator.sigma_N2m);
  EXPECT_EQ(q.estimator.T_n, p.estimator.T_n);
  EXPECT_NEAR(q.pipeline.theta_d_rad, p.pipeline.theta_d_rad, 1e-12);
  EXPECT_NEAR(q.pipeline.two_peg_leave_rad, p.pipeline.two_peg_leave_rad, 1e-12);
  EXPECT_EQ(q.pipeline.two_peg_skip_pressed, p.pipeline.two_peg_skip_pressed);
  EXPECT_DOUBLE_EQ(q.pipeline.leg_extension_m, p.pipeline.leg_extension_m);
  EXPECT_DOUBLE_EQ(q.model.mass_per_length_kg_per_m, p.model.mass_per_length_kg_per_m);
}

TEST(Params, TheTwoPegLeaveAngleIsTenDegreesAndOneBelowHalfADegreeIsRejected) {
  EXPECT_NEAR(loadParams(defaultParamsPath()).pipeline.two_peg_leave_rad, std::numbers::pi / 18.0, 1e-12);
  expectError(withLine(defaultText(), "two_peg_leave_deg", "two_peg_leave_deg: 0.25"),
              {"bad.yaml", "pipeline.two_peg_leave_deg", "0.25"});
}

// The pipeline's switches: the two-peg skip and first-hold check, the
// probe's fresh lines, the search leg's retry after a turn-back and its
// turn-back re-armed on each leg, the fixture's slack end re-zeroed, and
// the estimate updated only while both spans are taut.
TEST(Params, ThePipelinesSwitchesAreOnRoundTripOffAndANonBooleanIsRejected) {
  const std::pair<const char*, bool PipelineParams::*> switches[] = {
      {"two_peg_skip_pressed", &PipelineParams::two_peg_skip_pressed},
      {"two_peg_hold_check", &PipelineParams::two_peg_hold_check},
      {"probe_fresh_lines", &PipelineParams::probe_fresh_lines},
      {"turn_back_retry", &PipelineParams::turn_back_retry},
      {"turn_back_rearm_per_leg", &PipelineParams::turn_back_rearm_per_leg},
      {"fixture_slack_tare", &PipelineParams::fixture_slack_tare},
      {"fixture_finger_bend", &PipelineParams::fixture_finger_bend},
      {"estimate_when_taut", &PipelineParams::estimate_when_taut}};
  for (const auto& [name, member] : switches) {
    Params p = loadParams(defaultParamsPath());
    EXPECT_TRUE(p.pipeline.*member) << name;
    p.pipeline.*member = false;
    EXPECT_FALSE(parseParams(toYamlString(p), "roundtrip").pipeline.*member) << name;
    expectError(withLine(defaultText(), name, std::string(name) + ": sometimes"),
                {"bad.yaml", std::string("pipeline.") + name, "sometimes"});
  }
}

// The estimator's line switches: the torque's origin on, its board plane's
// part (stop 47) off, the hanging end taken off the pull (stop 48) on; each
// round-trips flipped, a non-boolean is one error naming the field.
TEST(Params, TheLineSwitchesAreOnAndOffRoundTripFlippedAndANonBooleanIsRejected) {
  const std::tuple<const char*, bool EstimatorParams::*, bool> switches[] = {
      {"torque_line_origin", &EstimatorParams::torque_line_origin, true},
      {"torque_line_in_plane", &EstimatorParams::torque_line_in_plane, false},
      {"hanging_end_off", &EstimatorParams::hanging_end_off, true}};
  for (const auto& [name, member, on] : switches) {
    Params p = loadParams(defaultParamsPath());
    EXPECT_EQ(p.estimator.*member, on) << name;
    p.estimator.*member = !on;
    EXPECT_EQ(parseParams(toYamlString(p), "roundtrip").estimator.*member, !on) << name;
    expectError(withLine(defaultText(), name, std::string(name) + ": maybe"),
                {"bad.yaml", std::string("estimator.") + name, "maybe"});
  }
}

TEST(Params, TheProbeStallTimeIsTwoSecondsRoundTripsAndANegativeOneIsRejected) {
  Params p = loadParams(defaultParamsPath());
  EXPECT_DOUBLE_EQ(p.pipeline.probe_stall_s, 2.0);
  p.pipeline.probe_stall_s = 0.0;  // never
  EXPECT_DOUBLE_EQ(parseParams(toYamlString(p), "roundtrip").pipeline.probe_stall_s, 0.0);
  expectError(withLine(defaultText(), "probe_stall_s", "probe_stall_s: -1"), {"bad.yaml", "pipeline.probe_stall_s", "-1"});
}

TEST(Params, TheDriftsTimeConstantAndBoundRoundTripAndOutOfRangeOnesAreRejected) {
  Params p = loadParams(defaultParamsPath());
  EXPECT_DOUBLE_EQ(p.pipeline.drift_tau_s, 5.0);
  EXPECT_DOUBLE_EQ(p.pipeline.drift_max_N, 0.02);
  p.pipeline.drift_tau_s = 0.0;  // never
  p.pipeline.drift_max_N = 0.05;
  const Params back = parseParams(toYamlString(p), "roundtrip");
  EXPECT_DOUBLE_EQ(back.pipeline.drift_tau_s, 0.0);
  EXPECT_DOUBLE_EQ(back.pipeline.drift_max_N, 0.05);
  expectError(withLine(defaultText(), "drift_tau_s", "drift_tau_s: -5"), {"bad.yaml", "pipeline.drift_tau_s", "-5"});
  expectError(withLine(defaultText(), "drift_max_N", "drift_max_N: 2"), {"bad.yaml", "pipeline.drift_max_N", "2"});
}

TEST(Params, TheLegExtensionIsFifteenMillimetresAndOneOverFiveCentimetresIsRejected) {
  EXPECT_DOUBLE_EQ(loadParams(defaultParamsPath()).pipeline.leg_extension_m, 0.015);
  expectError(withLine(defaultText(), "leg_extension_m", "leg_extension_m: 0.06"),
              {"bad.yaml", "pipeline.leg_extension_m", "0.06"});
}

TEST(Params, NegativeSigmaIsRejectedNamingFileFieldAndValue) {
  expectError(withLine(defaultText(), "sigma_N2mm", "sigma_N2mm: -0.05"), {"bad.yaml", "estimator.sigma_N2mm", "-0.05", "line"});
}

TEST(Params, MotionIsSearchOrRouteAndRoundTrips) {
  EXPECT_EQ(loadParams(defaultParamsPath()).pipeline.motion, PipelineParams::Motion::kSearch);
  const Params r = parseParams(withLine(defaultText(), "motion", "motion: route"), "route.yaml");
  EXPECT_EQ(r.pipeline.motion, PipelineParams::Motion::kRoute);
  EXPECT_EQ(parseParams(toYamlString(r), "roundtrip").pipeline.motion, PipelineParams::Motion::kRoute);
  expectError(withLine(defaultText(), "motion", "motion: wander"), {"bad.yaml", "pipeline.motion", "wander"});
  expectError(withLine(defaultText(), "route_approach_m", "route_approach_m: 0.5"),
              {"bad.yaml", "pipeline.route_approach_m", "0.5"});
}

TEST(Params, HoldBendIsAnAngleUpTo180DegAndRoundTrips) {
  EXPECT_NEAR(loadParams(defaultParamsPath()).estimator.hold_bend_rad, 12.0 * std::numbers::pi / 180.0, 1e-12);
  const Params never = parseParams(withLine(defaultText(), "hold_bend_deg", "hold_bend_deg: 180"), "never.yaml");
  EXPECT_NEAR(never.estimator.hold_bend_rad, std::numbers::pi, 1e-12);
  EXPECT_NEAR(parseParams(toYamlString(never), "roundtrip").estimator.hold_bend_rad, std::numbers::pi, 1e-12);
  expectError(withLine(defaultText(), "hold_bend_deg", "hold_bend_deg: 200"), {"bad.yaml", "estimator.hold_bend_deg", "200"});
  expectError(withLine(defaultText(), "hold_bend_deg", "hold_bend_deg: -1"), {"bad.yaml", "estimator.hold_bend_deg", "-1"});
}

TEST(Params, BendingStiffnessIsNonNegativeAndRoundTrips) {
  EXPECT_DOUBLE_EQ(loadParams(defaultParamsPath()).model.bending_stiffness_Nm2, 2.0e-5);
  const Params straight = parseParams(withLine(defaultText(), "bending_stiffness_Nm2", "bending_stiffness_Nm2: 0"), "s.yaml");
  EXPECT_EQ(straight.model.bending_stiffness_Nm2, 0.0);
  EXPECT_DOUBLE_EQ(parseParams(toYamlString(loadParams(defaultParamsPath())), "rt").model.bending_stiffness_Nm2, 2.0e-5);
  expectError(withLine(defaultText(), "bending_stiffness_Nm2", "bending_stiffness_Nm2: 0.02"),
              {"bad.yaml", "model.bending_stiffness_Nm2", "0.02"});
  expectError(withLine(defaultText(), "bending_stiffness_Nm2", "bending_stiffness_Nm2: -1"),
              {"bad.yaml", "model.bending_stiffness_Nm2", "-1"});
}

// An empty value is reported on its field's line, not on the next field's
// (yaml-cpp marks an empty value where the next token is).
TEST(Params, AnEmptyValueNamesItsOwnLine) {
  const std::string text = defaultText();
  const size_t at = text.find("\n  hold_bend_deg:");
  ASSERT_NE(at, std::string::npos);
  const long line = std::count(text.begin(), text.begin() + static_cast<long>(at) + 1, '\n') + 1;
  expectError(withLine(text, "hold_bend_deg", "hold_bend_deg:"),
              {"bad.yaml", "estimator.hold_bend_deg", "nothing", "(line " + std::to_string(line) + ")"});
}

TEST(Params, AMissingFileOrADirectoryIsNamedAsSuch) {
  const auto message = [](const std::string& file) {
    try {
      loadParams(file);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("/nonexistent/params.yaml"), "/nonexistent/params.yaml: no such file");
  const std::string dir = std::filesystem::path(defaultParamsPath()).parent_path().string();
  EXPECT_EQ(message(dir), dir + ": is a directory, not a file");
}

TEST(Params, ZeroTnIsRejected) {
  expectError(withLine(defaultText(), "T_n", "T_n: 0"), {"bad.yaml", "estimator.T_n", "0"});
}

TEST(Params, UnknownKeyIsRejected) {
  expectError(withLine(defaultText(), "sigma_N2mm", "sigma_N2mm: 0.05\n  sigmaa: 0.1"), {"estimator.sigmaa", "unknown"});
}

TEST(Params, MissingKeyIsRejected) {
  expectError(withLine(defaultText(), "q_mm2", "# q removed"), {"estimator.q_mm2", "missing"});
}

// The hint names a near spelling only when it is one: T_n and W_s are two
// edits apart, and both are real fields.
TEST(Params, AMissingShortFieldIsNotBlamedOnAnotherRealOne) {
  try {
    parseParams(withLine(defaultText(), "T_n", "# T_n removed"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("estimator.T_n"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("W_s"), std::string::npos) << msg;
  }
  expectError(withLine(defaultText(), "sigma_N2mm", "sigma_N2m: 0.05"), {"estimator.sigma_N2mm", "missing", "sigma_N2m'"});
}

TEST(Params, WrongTypeAndBrokenYamlAreRejected) {
  expectError(withLine(defaultText(), "eps_mm2", "eps_mm2: ten"), {"estimator.eps_mm2", "'ten'"});
  expectError("estimator: [1, 2", {"bad.yaml", "YAML"});
  try {
    loadParams("/nonexistent/params.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/params.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace capstan::engine
