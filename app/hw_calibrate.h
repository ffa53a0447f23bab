#pragma once

#include <string>

namespace capstan::app {

/// `capstan-run hw-calibrate`: the wrist calibration at the real cell. The
/// robot's own program moves both wrists through a few orientations (RAPID
/// with EGM position streaming: nothing here moves the arms, every EgmRobot
/// is answered with the current joints); whenever both arms have been still
/// for a second in an orientation new to either, the mean raw wrench and the
/// TCP orientation are taken as a static pose. With `poses` of them (or at
/// the timeout, with at least 3) each wrist's tool mass, centre of mass,
/// biases and sensor orientation are fitted (hardware::estimateToolCalibration)
/// and written to out_file in the calibration format. Returns 0 on success,
/// 1 when too few poses or a fit failed, 2 when the cell cannot be opened.
int hwCalibrate(const std::string& hw_config_file, int poses, double timeout_s, const std::string& out_file);

}  // namespace capstan::app
