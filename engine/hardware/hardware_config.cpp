#include "engine/hardware/hardware_config.h"

#include "engine/io/yaml_reader.h"

#include <filesystem>
#include <sstream>

namespace capstan::hardware {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::uint16_t port(engine::YamlMap& m, const std::string& key, int lo) {
  const int p = m.integer(key, lo);
  if (p > 65535) m.fail(key, "port " + std::to_string(p) + " is above 65535");
  return static_cast<std::uint16_t>(p);
}

Endpoint address(engine::YamlMap& m, const std::string& key, std::uint16_t p) {
  const std::string text = m.text(key);
  Endpoint e;
  if (!Endpoint::parse(text, p, e)) m.fail(key, "'" + text + "' is not an IPv4 address (a.b.c.d)");
  return e;
}

void readArm(engine::YamlMap m, const std::string& side, const Endpoint& local, FtAlignment alignment,
             ArmConfig& arm) {
  arm.egm.name = "egm " + side;
  arm.egm.local = local;
  arm.egm.local.port = port(m, "egm_port", 1);
  arm.egm.controller = address(m, "controller_address", 0);
  arm.ft.name = "ft " + side;
  const std::uint16_t sp = port(m, "sensor_port", 1);
  arm.ft.sensor = address(m, "sensor_address", sp);
  arm.ft.local = local;
  arm.ft.local.port = port(m, "sensor_local_port", 0);
  arm.ft.counts_per_force = m.positive("counts_per_force");
  arm.ft.counts_per_torque = m.positive("counts_per_torque");
  arm.ft.alignment = alignment;
  arm.force_limit_N = m.positive("force_limit_N");
  arm.torque_limit_Nm = m.positive("torque_limit_Nm");
  m.done();
}

void readWrist(engine::YamlMap m, WristCalibration& w) {
  engine::YamlMap pose = m.map("sensor_in_tcp");
  const Eigen::Vector3d t = pose.vec3("translation_m");
  const Eigen::Vector3d rpy = pose.vec3("rpy_deg") * kDegToRad;
  pose.done();
  w.X_TS = Eigen::Isometry3d::Identity();
  w.X_TS.translation() = t;
  // URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
  w.X_TS.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  engine::YamlMap tool = m.map("tool");
  w.tool.mass_kg = tool.nonNegative("mass_kg");
  w.tool.com_S_m = tool.vec3("com_m");
  w.tool.force_bias_N = tool.vec3("force_bias_N");
  w.tool.torque_bias_Nm = tool.vec3("torque_bias_Nm");
  tool.done();
  m.done();
}

void readCalibration(engine::YamlMap root, WristCalibration& right, WristCalibration& left) {
  readWrist(root.map("right"), right);
  readWrist(root.map("left"), left);
  root.done();
}

HardwareConfig readConfig(engine::YamlMap root, const std::string& file) {
  HardwareConfig c;
  c.file = file;
  c.control_rate_hz = root.numberIn("control_rate_hz", 10.0, 1000.0);
  Endpoint local;
  {
    const std::string text = root.text("local_address");
    if (!Endpoint::parse(text, 0, local)) root.fail("local_address", "'" + text + "' is not an IPv4 address");
  }
  const std::string align = root.choice("ft_alignment", {"mean", "latest"});
  const FtAlignment alignment = align == "mean" ? FtAlignment::kMeanSinceLastTick : FtAlignment::kLatest;
  c.bias_on_start = root.flag("bias_on_start");
  {
    engine::YamlMap w = root.map("watchdog");
    c.egm_missed_cycles = w.integer("egm_missed_cycles", 1);
    c.ft_timeout_s = w.positive("ft_timeout_ms") * 1e-3;
    w.done();
  }
  {
    engine::YamlMap l = root.map("limits");
    c.velocity_scale = l.numberIn("velocity_scale", 0.01, 1.0);
    c.max_tracking_error_rad = l.positive("max_tracking_error_deg") * kDegToRad;
    c.cell.safety.max_tension_N = l.positive("max_tension_N");
    c.cell.safety.workspace_min_B_m = l.vec3("workspace_min_m");
    c.cell.safety.workspace_max_B_m = l.vec3("workspace_max_m");
    if ((c.cell.safety.workspace_min_B_m.array() >= c.cell.safety.workspace_max_B_m.array()).any()) {
      l.fail("workspace_max_m", "must be above workspace_min_m on every axis");
    }
    c.cell.safety.max_tcp_speed_m_s = l.positive("max_tcp_speed_m_s");
    c.cell.safety.max_tcp_rate_rad_s = l.positive("max_tcp_rate_rad_s");
    l.done();
  }
  {
    engine::YamlMap arms = root.map("arms");
    readArm(arms.map("right"), "right", local, alignment, c.right);
    readArm(arms.map("left"), "left", local, alignment, c.left);
    arms.done();
    if (c.right.egm.local.port == c.left.egm.local.port) {
      arms.fail("left.egm_port", "both arms use port " + std::to_string(c.left.egm.local.port));
    }
  }
  {
    engine::YamlMap cable = root.map("cable");
    engine::CellKnowledge& k = c.cell;
    k.between_grippers_m = cable.positive("length_between_grippers_m");
    k.mass_per_length_kg_per_m = cable.nonNegative("mass_per_length_kg_per_m");
    k.diameter_m = cable.positive("diameter_m");
    k.bending_stiffness_Nm2 = cable.numberIn("bending_stiffness_Nm2", 0.0, 0.01);
    k.axial_stiffness_N = cable.nonNegative("axial_stiffness_N");
    k.friction_mu = cable.nonNegative("friction_mu");
    k.hanging_right_m = cable.nonNegative("hanging_right_m");
    k.hanging_left_m = cable.nonNegative("hanging_left_m");
    cable.done();
  }
  std::string calib = root.text("calibration");
  std::filesystem::path cp(calib);
  if (cp.is_relative()) cp = std::filesystem::path(file).parent_path() / cp;
  root.done();
  loadCalibration(cp.string(), c.right.calibration, c.left.calibration);
  return c;
}

void writeVec(std::ostream& o, const Eigen::Vector3d& v) { o << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; }

}  // namespace

void loadCalibration(const std::string& file, WristCalibration& right, WristCalibration& left) {
  readCalibration(engine::YamlMap::loadFile(file), right, left);
}

HardwareConfig loadHardwareConfig(const std::string& file) { return readConfig(engine::YamlMap::loadFile(file), file); }

HardwareConfig parseHardwareConfig(const std::string& text, const std::string& name) {
  return readConfig(engine::YamlMap::loadString(text, name), name);
}

std::string calibrationYaml(const WristCalibration& right, const WristCalibration& left) {
  std::ostringstream o;
  o.precision(9);
  o << "# Wrist calibration: the FT sensor frame in the TCP frame and the tool below it.\n";
  for (const auto& [name, w] : {std::pair<const char*, const WristCalibration*>{"right", &right}, {"left", &left}}) {
    const Eigen::Vector3d ypr = w->X_TS.linear().eulerAngles(2, 1, 0) / kDegToRad;
    o << name << ":\n  sensor_in_tcp:\n    translation_m: ";
    writeVec(o, w->X_TS.translation());
    o << "\n    rpy_deg: ";
    writeVec(o, Eigen::Vector3d(ypr.z(), ypr.y(), ypr.x()));
    o << "\n  tool:\n    mass_kg: " << w->tool.mass_kg << "\n    com_m: ";
    writeVec(o, w->tool.com_S_m);
    o << "\n    force_bias_N: ";
    writeVec(o, w->tool.force_bias_N);
    o << "\n    torque_bias_Nm: ";
    writeVec(o, w->tool.torque_bias_Nm);
    o << "\n";
  }
  return o.str();
}

engine::CellKnowledge cellKnowledge(const HardwareConfig& hw) {
  engine::CellKnowledge k = hw.cell;
  k.tool_right = hw.right.calibration.tool;
  k.tool_left = hw.left.calibration.tool;
  return k;
}

engine::EngineConfig hardwareEngineConfig(const HardwareConfig& hw, const engine::Params& params) {
  return engine::engineConfig(cellKnowledge(hw), params);
}

}  // namespace capstan::hardware
