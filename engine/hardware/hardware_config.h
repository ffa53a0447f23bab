#pragma once

#include "engine/cell_knowledge.h"

#include "engine/engine.h"
#include "engine/hardware/egm_client.h"
#include "engine/hardware/netft_client.h"
#include "engine/model/tool_compensation.h"

#include <Eigen/Geometry>

#include <string>

namespace capstan::hardware {

/// One wrist's calibration: where the sensor sits on the TCP, what hangs below it.
struct WristCalibration {
  Eigen::Isometry3d X_TS = Eigen::Isometry3d::Identity();  ///< sensor frame in the TCP frame.
  engine::ToolParams tool;                                 ///< mass, centre of mass, biases.
};

/// One arm and its wrist sensor.
struct ArmConfig {
  EgmConfig egm;
  NetFtConfig ft;
  double force_limit_N = 30.0;    ///< a raw force above this faults the backend.
  double torque_limit_Nm = 1.0;   ///< a raw torque above this faults the backend.
  WristCalibration calibration;
};

/// The real cell, from its YAML file (resources/hardware/yumi_cell.yaml is
/// the annotated template).
struct HardwareConfig {
  std::string file;                    ///< the file it was read from.
  double control_rate_hz = 250.0;      ///< EGM's cycle.
  ArmConfig right, left;
  int egm_missed_cycles = 3;           ///< watchdog: no EgmRobot for this many cycles -> fault.
  double ft_timeout_s = 0.020;         ///< watchdog: no RDT record for this long -> fault.
  double velocity_scale = 0.5;         ///< fraction of the URDF's joint velocity limits allowed.
  double max_tracking_error_rad = 0.035;  ///< the reference never leads the measured joint by more.
  bool bias_on_start = false;          ///< send "set software bias" to both boxes when connecting.
  /// The cell around the robot as its operator knows it: `limits:` and
  /// `cable:` (the wrists' tools are the arms' calibration, added by
  /// cellKnowledge).
  engine::CellKnowledge cell;
};

/// Reads and checks a hardware configuration (and the calibration file it
/// names, relative to it). Throws engine::ConfigError naming the file, the
/// field and the value.
HardwareConfig loadHardwareConfig(const std::string& file);
HardwareConfig parseHardwareConfig(const std::string& text, const std::string& name);

/// Reads a wrist calibration file (both wrists). Throws engine::ConfigError.
void loadCalibration(const std::string& file, WristCalibration& right, WristCalibration& left);
/// Writes both wrists' calibration as loadCalibration() reads it.
std::string calibrationYaml(const WristCalibration& right, const WristCalibration& left);

/// The engine configuration for the real cell.
/// What the operator of this cell knows of it (engine::CellKnowledge): the
/// `cable:` section and the wrists' calibration.
engine::CellKnowledge cellKnowledge(const HardwareConfig& hw);
engine::EngineConfig hardwareEngineConfig(const HardwareConfig& hw, const engine::Params& params);

}  // namespace capstan::hardware
