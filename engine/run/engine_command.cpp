#include "engine/run/engine_command.h"

#include "engine/engine.h"
#include "engine/primitives/primitive_factory.h"

namespace capstan::engine {

bool applyToEngine(const EngineCommand& c, Engine& e, std::string* why) {
  using K = EngineCommand::Kind;
  switch (c.kind) {
    case K::kRunPipeline:
      e.startPipeline(c.estimator);
      return true;
    case K::kStopPipeline:
      e.stopPipeline(c.reason);
      return true;
    case K::kPrimitive: {
      std::string reason;
      auto p = makePrimitive(c.primitive, c.values, e.graph(), c.tension_N, c.max_tension_N, &reason);
      if (!p) {
        if (why) *why = reason;
        return false;
      }
      e.stopPipeline("primitive started by the operator");
      e.run(std::move(p));
      return true;
    }
    case K::kSeek:
    case K::kResetFault:
    case K::kBiasSensors:
      break;
  }
  if (why) *why = "not an engine command";
  return false;
}

}  // namespace capstan::engine
