// The hardware configuration loader and the tool calibration routine.
#include "engine/hardware/hardware_config.h"
#include "engine/hardware/tool_calibration.h"
#include "engine/io/config_error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace capstan::hardware {
namespace {

std::string templateText() {
  std::ifstream f(std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_cell.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Parses the template with one edit, from a file next to the template's calibration.
HardwareConfig parseEdited(const std::string& from, const std::string& to) {
  std::string text = templateText();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return parseHardwareConfig(text, std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/edited.yaml");
}

std::string errorOf(const std::string& from, const std::string& to) {
  try {
    parseEdited(from, to);
  } catch (const engine::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HardwareConfig, TheTemplateLoads) {
  const HardwareConfig c = loadHardwareConfig(std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_cell.yaml");
  EXPECT_EQ(c.right.egm.local.port, 6512);
  EXPECT_EQ(c.left.egm.local.port, 6511);
  EXPECT_EQ(c.right.ft.sensor.port, 49152);
  EXPECT_EQ(c.right.egm.controller.addressString(), "192.168.125.1");
  EXPECT_EQ(c.egm_missed_cycles, 3);
  EXPECT_DOUBLE_EQ(c.ft_timeout_s, 0.020);
  EXPECT_DOUBLE_EQ(c.right.calibration.tool.mass_kg, 0.25);
  EXPECT_NEAR(c.left.calibration.X_TS.translation().z(), -0.129, 1e-12);
  const auto ec = hardwareEngineConfig(c, engine::Params{});
  EXPECT_DOUBLE_EQ(ec.dlo_between_grippers_m, 0.30);
  EXPECT_DOUBLE_EQ(ec.safety.max_tcp_speed_m_s, 0.05);
}

TEST(HardwareConfig, BadFieldsAreNamedWithTheirValue) {
  EXPECT_NE(errorOf("egm_port: 6512", "egm_port: 70000").find("arms.right.egm_port"), std::string::npos);
  EXPECT_NE(errorOf("controller_address: 192.168.125.1   #", "controller_address: 192.168.300.1   #")
                .find("'192.168.300.1' is not an IPv4 address"),
            std::string::npos);
  EXPECT_NE(errorOf("ft_alignment: mean", "ft_alignment: median").find("ft_alignment"), std::string::npos);
  EXPECT_NE(errorOf("egm_port: 6511", "egm_port: 6512").find("both arms use port 6512"), std::string::npos);
  EXPECT_NE(errorOf("  ft_timeout_ms: 20", "  ft_timeout_ms: -1").find("watchdog.ft_timeout_ms"), std::string::npos);
  EXPECT_NE(errorOf("    torque_limit_Nm: 0.5\n  left", "    torque_limt_Nm: 0.5\n  left").find("torque_limt_Nm"),
            std::string::npos);
  EXPECT_NE(errorOf("calibration: yumi_calibration.yaml", "calibration: missing.yaml").find("missing.yaml"),
            std::string::npos);
  for (const std::string& msg : {errorOf("egm_port: 6512", "egm_port: 70000")}) {
    EXPECT_NE(msg.find("edited.yaml"), std::string::npos) << msg;
  }
}

TEST(HardwareConfig, CalibrationRoundTrips) {
  WristCalibration r, l;
  r.X_TS.translation() = Eigen::Vector3d(0.001, -0.002, -0.13);
  r.X_TS.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.tool.mass_kg = 0.31;
  r.tool.com_S_m = Eigen::Vector3d(0.001, 0.002, 0.04);
  r.tool.force_bias_N = Eigen::Vector3d(0.1, -0.2, 0.3);
  l = r;
  l.tool.mass_kg = 0.29;
  const auto dir = std::filesystem::temp_directory_path() / "capstan_calib_test";
  std::filesystem::create_directories(dir);
  const auto file = (dir / "calib.yaml").string();
  std::ofstream(file) << calibrationYaml(r, l);
  WristCalibration r2, l2;
  loadCalibration(file, r2, l2);
  EXPECT_TRUE(r2.X_TS.isApprox(r.X_TS, 1e-8));
  EXPECT_NEAR(r2.tool.mass_kg, 0.31, 1e-12);
  EXPECT_NEAR(l2.tool.mass_kg, 0.29, 1e-12);
  EXPECT_TRUE(r2.tool.force_bias_N.isApprox(r.tool.force_bias_N, 1e-9));
}

TEST(ToolCalibration, RecoversMassCentreAndBiasesFromStaticPoses) {
  engine::ToolParams truth;
  truth.mass_kg = 0.27;
  truth.com_S_m = Eigen::Vector3d(0.004, -0.003, 0.052);
  truth.force_bias_N = Eigen::Vector3d(0.3, -0.1, 0.6);
  truth.torque_bias_Nm = Eigen::Vector3d(0.01, 0.002, -0.004);
  const Eigen::Vector3d g(0, 0, -9.81);
  // The sensor sits 4 deg off the URDF's orientation on the TCP.
  const Eigen::Matrix3d R_TS = Eigen::AngleAxisd(4.0 * 3.14159265358979323846 / 180.0,
                                                 Eigen::Vector3d(0.3, -0.5, 1.0).normalized()).toRotationMatrix();
  std::vector<StaticPose> poses;
  std::srand(7);
  for (const Eigen::Vector3d& axis_angle :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.2, 0, 0), Eigen::Vector3d(0, 1.2, 0), Eigen::Vector3d(0.8, 0.8, 0.3),
        Eigen::Vector3d(-1.0, 0.4, 1.0), Eigen::Vector3d(0, -1.5, 0.5)}) {
    StaticPose p;
    p.R_BT = axis_angle.norm() > 0 ? Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix()
                                   : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d w = truth.mass_kg * ((p.R_BT * R_TS).transpose() * g);
    p.wrench_S.force_N = truth.force_bias_N + w + Eigen::Vector3d::Random() * 0.005;
    p.wrench_S.torque_Nm = truth.torque_bias_Nm + truth.com_S_m.cross(w) + Eigen::Vector3d::Random() * 0.0002;
    poses.push_back(p);
  }
  const ToolCalibrationResult r = estimateToolCalibration(poses);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.tool.mass_kg, truth.mass_kg, 0.002);
  EXPECT_LT((r.tool.com_S_m - truth.com_S_m).norm(), 0.002);
  EXPECT_LT((r.tool.force_bias_N - truth.force_bias_N).norm(), 0.01);
  EXPECT_LT((r.tool.torque_bias_Nm - truth.torque_bias_Nm).norm(), 0.0005);
  EXPECT_LT(r.force_rms_N, 0.01);
  const double angle_deg = Eigen::AngleAxisd(r.R_TS.transpose() * R_TS).angle() * 180.0 / 3.14159265358979323846;
  EXPECT_LT(angle_deg, 0.2) << "the sensor's orientation on the TCP, from 4 deg off";
  // The result compensates a raw reading to zero, as the engine applies it.
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  X_BS.linear() = poses[3].R_BT * r.R_TS;
  const auto c = engine::compensateTool(poses[3].wrench_S, X_BS, Eigen::Vector3d::Zero(), r.tool);
  EXPECT_LT(c.force_B_N.norm(), 0.02);

  // Poses that all turn about the gravity axis cannot tell the centre of mass.
  std::vector<StaticPose> flat;
  for (double a : {0.0, 1.0, 2.0, 3.0}) {
    StaticPose p;
    p.R_BT = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.wrench_S.force_N = truth.mass_kg * (p.R_BT.transpose() * g);
    flat.push_back(p);
  }
  const auto bad = estimateToolCalibration(flat);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("one plane"), std::string::npos) << bad.error;
  EXPECT_FALSE(estimateToolCalibration({poses[0], poses[1]}).ok);
}

}  // namespace
}  // namespace capstan::hardware
