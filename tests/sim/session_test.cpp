// The default demo session, headless, end to end.
#include "engine/config/params.h"
#include "engine/io/session_script.h"
#include "sim/session_runner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

namespace capstan::sim {
namespace {

TEST(Session, TheDemoScriptPassesHeadless) {
  const auto script = engine::loadSessionScript(std::string(CAPSTAN_RESOURCE_DIR) + "/scripts/demo.yaml");
  const std::string out = ::testing::TempDir() + "/capstan_session";
  const SessionResult r = runSession(script, engine::defaultParamsPath(), out);
  EXPECT_TRUE(r.ok) << r.failure << "\n" << r.log;
  EXPECT_NE(r.log.find("assert_classes ok"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out + "/graph.json"));
}

TEST(Session, AFailedAssertionNamesTheLine) {
  const auto script = engine::parseSessionScript(
      "- knowledge: perfect\n- load_scenario: config2\n- run_pipeline: {}\n- wait: {event: done, timeout_s: 200}\n"
      "- assert_classes: {U: 2}\n",
      "check.yaml");
  const SessionResult r = runSession(script, engine::defaultParamsPath(), ::testing::TempDir() + "/capstan_session2");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("check.yaml:5"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("found 0"), std::string::npos) << r.failure;
}

// Each load_scenario step tells the window its scenario, so a session over
// several cells shows (and screenshots) each one's own obstacles: the
// console and the headless runner had kept the first one's.
TEST(Session, EachLoadedScenarioReachesTheHooks) {
  const auto script = engine::parseSessionScript(
      "- load_scenario: config1\n- wait: {time_s: 0.1}\n- load_scenario: config4\n- wait: {time_s: 0.1}\n", "two.yaml");
  std::vector<std::string> loaded;
  std::vector<std::size_t> obstacles;
  SessionHooks hooks;
  hooks.scenario_loaded = [&](const Scenario& sc) {
    loaded.push_back(sc.name);
    obstacles.push_back(sc.obstacles.size());
  };
  const SessionResult r = runSession(script, engine::defaultParamsPath(), ::testing::TempDir() + "/capstan_session3", hooks);
  EXPECT_TRUE(r.ok) << r.failure;
  ASSERT_EQ(loaded, (std::vector<std::string>{"config1", "config4"}));
  EXPECT_EQ(obstacles[0], 2u) << "configuration 1's two pegs";
  EXPECT_EQ(obstacles[1], 1u) << "configuration 4's fixture";
}

}  // namespace
}  // namespace capstan::sim
