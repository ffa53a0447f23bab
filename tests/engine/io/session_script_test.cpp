#include "engine/io/config_error.h"
#include "engine/io/session_script.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

std::string errorOf(const std::string& text) {
  try {
    parseSessionScript(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SessionScript, TheDemoParses) {
  const SessionScript s = loadSessionScript(std::string(CAPSTAN_RESOURCE_DIR) + "/scripts/demo.yaml");
  ASSERT_GE(s.steps.size(), 5u);
  EXPECT_EQ(s.steps[0].kind, ScriptStep::Kind::kKnowledge);  // the demo states what the engine is told
  EXPECT_EQ(s.steps[1].kind, ScriptStep::Kind::kLoadScenario);
  EXPECT_EQ(s.steps[1].text, "config1");
  bool asserts = false;
  for (const auto& st : s.steps) {
    if (st.kind == ScriptStep::Kind::kAssertClass) {
      asserts = true;
      EXPECT_DOUBLE_EQ(st.values.at("U"), 2.0);
    }
    EXPECT_GT(st.line, 0);
  }
  EXPECT_TRUE(asserts);
}

TEST(SessionScript, ParsesEveryStep) {
  const SessionScript s = parseSessionScript(
      "- load_scenario: config2\n- run_pipeline: {estimator: one-sensor}\n- wait: {event: done, timeout_s: 90}\n"
      "- wait: {time_s: 0.5}\n- primitive: {type: B, arm: right, direction: [1, 0, 0], distance_m: 0.02}\n"
      "- camera: side\n- screenshot: x.png\n- assert_classes: {B: 2}\n- assert_points: 2\n",
      "ok.yaml");
  ASSERT_EQ(s.steps.size(), 9u);
  EXPECT_EQ(s.steps[1].text, "one-sensor");
  EXPECT_EQ(s.steps[2].kind, ScriptStep::Kind::kWaitEvent);
  EXPECT_DOUBLE_EQ(s.steps[2].number, 90.0);
  EXPECT_EQ(s.steps[3].kind, ScriptStep::Kind::kWaitTime);
  EXPECT_EQ(s.steps[4].primitive, "B");
  EXPECT_DOUBLE_EQ(s.steps[4].values.at("arm_left"), 0.0);
  EXPECT_DOUBLE_EQ(s.steps[4].values.at("direction0"), 1.0);
  EXPECT_EQ(s.steps[8].line, 9);
}

TEST(SessionScript, ABadStepNamesTheLine) {
  EXPECT_NE(errorOf("- load_scenario: config1\n- run_pipelin: {}\n").find("line 2"), std::string::npos);
  EXPECT_NE(errorOf("- load_scenario: config1\n- wait: {event: converged}\n").find("timeout_s"), std::string::npos);
  EXPECT_NE(errorOf("- wait: {event: banana, timeout_s: 3}\n").find("'banana'"), std::string::npos);
  EXPECT_NE(errorOf("- primitive: {type: Z}\n").find("'Z'"), std::string::npos);
  EXPECT_NE(errorOf("- primitive: {type: C, distance_m: 3}\n").find("distance_m"), std::string::npos);
  EXPECT_NE(errorOf("- primitive: {type: A, distance_m: far}\n").find("'far'"), std::string::npos);
  EXPECT_NE(errorOf("- camera: below\n").find("'below'"), std::string::npos);
  EXPECT_NE(errorOf("- assert_classes: {G: 1}\n").find("G"), std::string::npos);
  EXPECT_NE(errorOf("load_scenario: config1\n").find("list"), std::string::npos);
  EXPECT_NE(errorOf("- [unclosed\n").find("YAML"), std::string::npos);
  EXPECT_NE(errorOf("- {load_scenario: a, camera: top}\n").find("one key"), std::string::npos);
}

TEST(SessionScript, KnowledgeIsOperatorOrPerfect) {
  const SessionScript s = parseSessionScript("- knowledge: perfect\n- load_scenario: config1\n", "k.yaml");
  ASSERT_EQ(s.steps.size(), 2u);
  EXPECT_EQ(s.steps[0].kind, ScriptStep::Kind::kKnowledge);
  EXPECT_EQ(s.steps[0].text, "perfect");
  try {
    parseSessionScript("- knowledge: exact\n", "k.yaml");
    FAIL() << "accepted knowledge: exact";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exact"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("k.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace capstan::engine
