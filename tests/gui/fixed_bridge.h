#pragma once

#include "ui/console_bridge.h"

namespace capstan {

/// A bridge with one fixed state (the engine ticked a fixed number of
/// times): the window shows it once; commands go nowhere.
class FixedBridge : public ui::ConsoleBridge {
 public:
  explicit FixedBridge(ui::ConsoleState s) : state_(std::move(s)) {}
  bool take(ui::ConsoleState* out) override {
    if (taken_) return false;
    *out = state_;
    taken_ = true;
    return true;
  }
  void post(const engine::EngineCommand&) override {}
  void setEstop(bool) override {}
  void setSpeed(double) override {}
  void setPaused(bool) override {}

 private:
  ui::ConsoleState state_;
  bool taken_ = false;
};

}  // namespace capstan
