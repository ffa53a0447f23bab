// `capstan-run hw-check` against the loopback fakes: exit 0 on a healthy
// cell, exit 1 naming the stream that is silent.
#include "cell_fakes.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <filesystem>
#include <sstream>
#include <sys/wait.h>

namespace capstan::hardware {
namespace {

using capstan::testing::FakeEgmController;
using capstan::testing::FakeNetFtBox;

std::uint16_t freePort() {
  capstan::testing::RawUdp probe("127.0.0.1", 0);
  return probe.port();
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

void replaceOnce(std::string& s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
}

struct CommandRun {
  int exit_code = -1;
  std::string output;
};

CommandRun hwCheck(const std::string& config, double seconds) {
  const std::string cmd = std::string(CAPSTAN_RUN) + " hw-check --hw-config " + config + " --duration-s " +
                          std::to_string(seconds) + " 2>&1";
  CommandRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof(buf), p)) r.output += buf;
  const int status = p ? pclose(p) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class HwCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    ft_right.start();
    ft_left.start();
    egm_right_port = freePort();
    egm_left_port = freePort();
    std::ifstream in(std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_cell.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    replaceAll(text, "192.168.125.1", "127.0.0.1");
    replaceOnce(text, "192.168.1.1", "127.0.0.1");
    replaceOnce(text, "192.168.1.2", "127.0.0.1");
    replaceOnce(text, "sensor_port: 49152", "sensor_port: " + std::to_string(ft_right.port()));
    replaceOnce(text, "sensor_port: 49152", "sensor_port: " + std::to_string(ft_left.port()));
    replaceOnce(text, "egm_port: 6512", "egm_port: " + std::to_string(egm_right_port));
    replaceOnce(text, "egm_port: 6511", "egm_port: " + std::to_string(egm_left_port));
    replaceOnce(text, "calibration: yumi_calibration.yaml",
                "calibration: " + std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_calibration.yaml");
    const auto dir = std::filesystem::temp_directory_path() / "capstan_hw_check";
    std::filesystem::create_directories(dir);
    config = (dir / "cell.yaml").string();
    std::ofstream(config) << text;
  }
  FakeNetFtBox ft_right{"127.0.0.1", 1e6, 1e6}, ft_left{"127.0.0.1", 1e6, 1e6};
  std::uint16_t egm_right_port = 0, egm_left_port = 0;
  std::string config;
};

TEST_F(HwCheck, AHealthyCellExitsZeroAndNothingMoves) {
  ft_right.setWrench({0.5, 0, -1.25, 0, 0, 0});
  FakeEgmController right("127.0.0.1", egm_right_port), left("127.0.0.1", egm_left_port);
  right.setJointsDeg({10, -20, 30, 40, 50, 60}, -70);
  left.setJointsDeg({-10, -20, 30, 40, 50, 60}, 70);
  right.start();
  left.start();
  const CommandRun r = hwCheck(config, 2.5);
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("every stream healthy"), std::string::npos);
  EXPECT_NE(r.output.find("F [0.500 0.000 -1.250] N"), std::string::npos);
  EXPECT_NE(r.output.find("  -70.000"), std::string::npos);  // the arm angle, from the external joint
  EXPECT_GT(right.replies(), 500u);
  // Answered with the current position: the joints have not moved.
  const auto j = right.jointsDeg();
  EXPECT_NEAR(j[0], 10.0, 1e-9);
  EXPECT_NEAR(j[6], -70.0, 1e-9);
}

TEST_F(HwCheck, ASilentArmExitsOneAndIsNamed) {
  FakeEgmController right("127.0.0.1", egm_right_port);
  right.start();  // the left controller never speaks
  const CommandRun r = hwCheck(config, 1.5);
  std::printf("%s", r.output.c_str());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("FAILED egm left: nothing received"), std::string::npos);
  EXPECT_EQ(r.output.find("FAILED egm right"), std::string::npos);
}

TEST_F(HwCheck, ABadConfigurationIsOneClearError) {
  std::ofstream(config, std::ios::app) << "surprise_field: 1\n";
  const CommandRun r = hwCheck(config, 1.0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("surprise_field"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cell.yaml"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace capstan::hardware
