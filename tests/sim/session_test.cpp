// The default demo session, headless, end to end.
#include "engine/config/params.h"
#include "engine/io/session_script.h"
#include "sim/session_runner.h"

#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace capstan::sim
