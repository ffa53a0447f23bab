#pragma once

#include "engine/core/types.h"

#include <string>

namespace capstan::engine {

/// What a backend can do.
struct BackendCapabilities {
  std::string name;                 ///< "sim", "hardware", "replay".
  double control_rate_hz = 250.0;   ///< the rate read()/write() pairs are expected at.
  bool ground_truth = false;        ///< Measurement::truth is filled.
  bool joint_velocity = true;       ///< accepts Command::Mode::kJointVelocity.
  bool cartesian_twist = false;     ///< accepts Command::Mode::kCartesianTwist.
  bool realtime = false;            ///< read() paces itself to wall time (hardware).
};

/// The one interface between the engine and a cell: the simulated cell, the
/// real robot (ABB EGM + ATI Net F/T) or a log replay. The engine tick calls
/// read() once, then write() once. read() and write() never throw: a fault
/// becomes Measurement::status and the backend holds the arms still.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendCapabilities capabilities() const = 0;
  /// The latest measurement (a simulator returns the state after the last write()).
  virtual Measurement read() = 0;
  /// The command for the next control period (a simulator advances by one period).
  virtual void write(const Command& command) = 0;
  /// Stops the arms and releases the connection; read() then reports kStopped.
  virtual void stop() = 0;
};

}  // namespace capstan::engine
