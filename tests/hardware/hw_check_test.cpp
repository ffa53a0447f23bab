// `capstan-run hw-check` against the loopback fakes: exit 0 on a healthy
// cell, exit 1 naming the stream that is silent.
#include "cell_fakes.h"

#include "engine/control/robot_model.h"
#include "engine/hardware/egm_messages.h"
#include "engine/hardware/hardware_config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <filesystem>
#include <sstream>
#include <sys/wait.h>
#include <thread>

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

CommandRun capstanRun(const std::string& args) {
  const std::string cmd = std::string(CAPSTAN_RUN) + " " + args + " 2>&1";
  CommandRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  while (p && fgets(buf, sizeof(buf), p)) r.output += buf;
  const int status = p ? pclose(p) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CommandRun hwCheck(const std::string& config, double seconds) {
  return capstanRun("hw-check --hw-config " + config + " --duration-s " + std::to_string(seconds));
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
    // The wide watchdog (cell_fakes.h).
    replaceOnce(text, "egm_missed_cycles: 3",
                "egm_missed_cycles: " + std::to_string(capstan::testing::kWideEgmMissedCycles));
    replaceOnce(text, "ft_timeout_ms: 20",
                "ft_timeout_ms: " + std::to_string(std::lround(1e3 * capstan::testing::kWideFtTimeout_s)));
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
  // It answered the controller all along (a silent client loses the EGM
  // session): most of its cycles, counted against what the fake sent, not
  // against the wall clock (a VM with half its CPU stolen wakes the loop
  // late and it answers the newer of two messages: 465 of 625 seen).
  EXPECT_GT(static_cast<double>(right.replies()), 0.6 * static_cast<double>(right.sent()));
  EXPECT_GT(right.replies(), 100u);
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

// The wrist calibration at the cell: the controller streams five still
// poses (its own program moves the wrists), the boxes read what gravity
// puts on a known tool; hw-calibrate recovers that tool and the sensors'
// orientation on the TCP.
TEST_F(HwCheck, HwCalibrateRecoversTheToolsFromStillPoses) {
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  FakeEgmController right("127.0.0.1", egm_right_port), left("127.0.0.1", egm_left_port);
  right.setFollowReferences(false);
  left.setFollowReferences(false);
  engine::ToolParams tool;
  tool.mass_kg = 0.262;
  tool.com_S_m = Eigen::Vector3d(0.002, -0.001, 0.047);
  tool.force_bias_N = Eigen::Vector3d(0.2, -0.3, 0.1);
  tool.torque_bias_Nm = Eigen::Vector3d(0.004, -0.002, 0.001);
  const Eigen::Matrix3d R_TS = Eigen::AngleAxisd(3.0 * 3.14159265358979323846 / 180.0, Eigen::Vector3d(1, 1, 0).normalized())
                                   .toRotationMatrix();
  auto setPose = [&](FakeEgmController& egm, FakeNetFtBox& box, engine::Arm arm, const Eigen::VectorXd& q) {
    std::vector<double> robot_deg, ext_deg;
    YumiJointMap::fromUrdf(q, robot_deg, ext_deg);
    std::array<double, 6> j{};
    for (int i = 0; i < 6; ++i) j[i] = robot_deg[i];
    const Eigen::Matrix3d R_BS = robot.arm(arm).tcpPose(q).rotation() * R_TS;
    const Eigen::Vector3d w = tool.mass_kg * (R_BS.transpose() * Eigen::Vector3d(0, 0, -9.81));
    const Eigen::Vector3d f = tool.force_bias_N + w, t = tool.torque_bias_Nm + tool.com_S_m.cross(w);
    box.setWrench({f.x(), f.y(), f.z(), t.x(), t.y(), t.z()});
    egm.setJointsDeg(j, ext_deg[0]);
  };
  const double d = 3.14159265358979323846 / 180.0;
  const std::vector<std::array<double, 3>> wrist = {{0, 0, 0}, {0, 50, 0}, {40, -40, 90}, {-60, 30, -90}, {20, 70, 180}};
  std::atomic<bool> done{false};
  right.start();
  left.start();
  std::thread mover([&] {
    for (const auto& wj : wrist) {
      for (engine::Arm arm : {engine::Arm::kRight, engine::Arm::kLeft}) {
        Eigen::Matrix<double, 7, 1> offset = Eigen::Matrix<double, 7, 1>::Zero();
        offset.tail<3>() = Eigen::Vector3d(wj[0], wj[1], wj[2]) * d;  // joints 4, 5, 6
        const Eigen::VectorXd q = robot.arm(arm).clampToLimits(robot.home(arm) + offset);
        setPose(arm == engine::Arm::kRight ? right : left, arm == engine::Arm::kRight ? ft_right : ft_left, arm, q);
      }
      // 2.5 s a pose for hw-calibrate's 1 s of stillness (1.4 s was too
      // short once when the VM had half its CPU stolen and a pose was missed).
      for (int i = 0; i < 250 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  const std::string out = (std::filesystem::path(config).parent_path() / "fitted.yaml").string();
  std::filesystem::remove(out);
  const CommandRun r = capstanRun("hw-calibrate --hw-config " + config + " --poses 5 --duration-s 20 --out " + out);
  done = true;
  mover.join();
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.exit_code, 0);
  WristCalibration cr, cl;
  loadCalibration(out, cr, cl);
  for (const WristCalibration* c : {&cr, &cl}) {
    EXPECT_NEAR(c->tool.mass_kg, tool.mass_kg, 0.002);
    EXPECT_LT((c->tool.com_S_m - tool.com_S_m).norm(), 0.002);
    EXPECT_LT((c->tool.force_bias_N - tool.force_bias_N).norm(), 0.01);
    EXPECT_LT((c->tool.torque_bias_Nm - tool.torque_bias_Nm).norm(), 0.0005);
    EXPECT_LT(Eigen::AngleAxisd(c->X_TS.linear().transpose() * R_TS).angle() / d, 0.3);
    EXPECT_NEAR(c->X_TS.translation().z(), -0.129, 1e-9) << "the translation stays as measured";
  }
}

}  // namespace
}  // namespace capstan::hardware
