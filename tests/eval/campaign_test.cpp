// The campaign report's statistics and its shard records.
#include "eval/campaign.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace capstan::eval {
namespace {

TEST(Campaign, WilsonIntervalMatchesTheFormula) {
  // 8 of 10: the textbook interval is [0.490, 0.943].
  const auto ci = wilson95(8, 10);
  EXPECT_NEAR(ci[0], 0.4902, 1e-3);
  EXPECT_NEAR(ci[1], 0.9433, 1e-3);
  // All successes: the upper bound is 1, the lower one is not.
  const auto all = wilson95(40, 40);
  EXPECT_DOUBLE_EQ(all[1], 1.0);
  EXPECT_NEAR(all[0], 0.9124, 1e-3);
  EXPECT_EQ(wilson95(0, 0), (std::array<double, 2>{0.0, 1.0}));
}

TEST(Campaign, QuantilesInterpolate) {
  EXPECT_DOUBLE_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);
  EXPECT_NEAR(quantile({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.0, 1e-12);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(Campaign, ARunRecordReadsBackAsWritten) {
  RunRecord r;
  r.scenario = "pegs_2_3";
  r.family = "pegs";
  r.seed = 4;
  r.success = false;
  r.modes = {"missed", "extra"};
  r.details = {"missed: peg2/peg: no point", "extra: point 7"};
  r.drawn["friction_mu"] = 0.2;
  RunRecord::Element e;
  e.element = "peg1/peg";
  e.true_class = "U";
  e.cls = "U";
  e.matched = true;
  e.error_surface_mm = {0.5, 1.5, 0.25};
  r.elements.push_back(e);
  const RunRecord back = runRecordFromYaml(toYaml(r));
  EXPECT_EQ(back.scenario, r.scenario);
  EXPECT_EQ(back.modes, r.modes);
  EXPECT_EQ(back.details, r.details);
  EXPECT_DOUBLE_EQ(back.drawn.at("friction_mu"), 0.2);
  ASSERT_EQ(back.elements.size(), 1u);
  EXPECT_EQ(back.elements[0].error_surface_mm, e.error_surface_mm);
}

TEST(Campaign, TheReportCountsEveryFailureMode) {
  std::vector<RunRecord> runs(3);
  runs[0].family = runs[1].family = runs[2].family = "pegs";
  runs[0].success = true;
  runs[1].modes = {"missed"};
  runs[2].modes = {"missed", "timed_out"};
  const auto dir = std::filesystem::temp_directory_path() / "capstan_campaign_report";
  std::filesystem::remove_all(dir);
  const std::string md = writeCampaignReport(runs, dir.string(), YAML::Node());
  const YAML::Node n = YAML::LoadFile((dir / "summary.json").string());
  EXPECT_EQ(n["families"]["pegs"]["succeeded"].as<int>(), 1);
  EXPECT_EQ(n["failure_modes"]["missed"].as<int>(), 2);
  EXPECT_EQ(n["failure_modes"]["timed_out"].as<int>(), 1);
  EXPECT_EQ(n["failure_modes"]["extra"].as<int>(), 0);
  EXPECT_NE(md.find("| pegs | 3 | 1 |"), std::string::npos) << md;
}

TEST(Campaign, AtomicWritesLeaveNoTemporaryFile) {
  const auto p = std::filesystem::temp_directory_path() / "capstan_atomic.json";
  writeFileAtomically(p.string(), "{\"a\": 1}\n");
  EXPECT_TRUE(std::filesystem::exists(p));
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".tmp"));
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "{\"a\": 1}");
}

}  // namespace
}  // namespace capstan::eval
