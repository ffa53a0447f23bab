#pragma once

#include <string>

namespace capstan::app {

/// `capstan-run hw-check`: connects to both arms (EGM) and both sensors
/// (Net F/T) without moving anything (each EgmRobot is answered with the
/// arm's current joints as the reference), runs for duration_s and prints,
/// per stream, the rate, the loss and sequence gaps, what was dropped, the
/// latest joints and the latest wrench. Returns 0 when every stream is
/// healthy, 1 otherwise (the failing streams named), 2 when the cell's
/// sockets cannot be opened.
int hwCheck(const std::string& hw_config_file, double duration_s);

}  // namespace capstan::app
