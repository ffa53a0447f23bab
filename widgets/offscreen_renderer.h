#pragma once

#include "widgets/scene_data.h"
#include "widgets/scene_graph.h"

#include <memory>
#include <string>

namespace capstan::widgets {

/// Renders the 3D scene without a display and without Qt's windowing: a
/// Mesa EGL surfaceless context (EGL_PLATFORM_SURFACELESS_MESA, desktop GL)
/// with our own framebuffer object, the same SceneGraph the console draws,
/// read back and written as PNG (PLATFORM.md, "Headless"). For headless
/// scripted sessions' screenshots.
class OffscreenRenderer {
 public:
  OffscreenRenderer();
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Creates the context and a w x h framebuffer. False with error set
  /// (no EGL surfaceless support, no GL 3.0 framebuffer objects).
  bool init(int width, int height, std::string& error);
  void setPreset(SceneGraph::Preset p) { preset_ = p; }
  /// Draws `data` from the current preset and writes a PNG. False with error.
  bool render(const SceneData& data, const std::string& png_path, std::string& error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SceneGraph::Preset preset_ = SceneGraph::kFront;
};

}  // namespace capstan::widgets
