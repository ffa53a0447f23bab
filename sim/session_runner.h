#pragma once

#include "engine/engine.h"
#include "engine/io/session_script.h"

#include <functional>
#include <string>

namespace capstan::sim {

/// What a session does with the steps only a window can do (camera,
/// screenshot); the headless runner leaves them empty.
struct SessionHooks {
  std::function<bool(const std::string& preset)> camera;
  std::function<bool(const std::string& path)> screenshot;
  /// After every tick, with the pipeline events it produced (for a window).
  std::function<void(engine::Engine& engine, const std::vector<engine::PipelineEvent>& fresh)> on_tick;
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
