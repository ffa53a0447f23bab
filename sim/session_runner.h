#pragma once

#include "engine/run/engine_command.h"
#include "engine/snapshot.h"
#include "engine/io/session_script.h"
#include "sim/scenario.h"

#include <functional>
#include <optional>
#include <vector>
#include <string>

namespace capstan::sim {

/// What a session does with the steps only a window can do (camera,
/// screenshot); the headless runner leaves them empty.
struct SessionHooks {
  /// After a load_scenario step loaded its scenario (a window shows its
  /// cell and starts its plots and log over).
  std::function<void(const Scenario& scenario)> scenario_loaded;
  std::function<bool(const std::string& preset)> camera;
  std::function<bool(const std::string& path)> screenshot;
  /// After every tick: its snapshot (the events it produced in it) and the
  /// truth element of the active estimate, if scored (for a window).
  std::function<void(const engine::Snapshot& snapshot, const std::optional<Eigen::Vector3d>& truth_B)> on_tick;
  /// Before every tick: the operator's queued commands (a window's buttons).
  std::function<std::vector<engine::EngineCommand>()> commands;
  /// Before every tick: whether the e-stop is engaged.
  std::function<bool()> estop;
};

/// The outcome of a session.
struct SessionResult {
  bool ok = true;
  std::string failure;   ///< "file:line: why" of the first failed step.
  std::string log;       ///< one line per step and per pipeline event.
  bool wrote_graph = false;  ///< graph.json written (a scenario was loaded).
};

/// Plays a scripted session on the simulated cell through the engine tick
/// (headless, as fast as the cell runs): load a scenario, run the pipeline or
/// a primitive, wait for an event or a time, assert classifications. Writes
/// the final graph and the session log into out_dir.
SessionResult runSession(const engine::SessionScript& script, const std::string& params_file,
                         const std::string& out_dir, const SessionHooks& hooks = {});

}  // namespace capstan::sim
