// An OSMesa GL context (no display) for MuJoCo's offscreen rendering; what is drawn into it is the viewer's
// (tools/view/scene.hpp: view::Renderer with its offscreen buffer).
#pragma once

#include <memory>

namespace juggler::render {

//! An OSMesa RGBA context of width x height, current on the calling thread from construction on. One per
//! thread.
class OffscreenContext {
 public:
  //! Throws std::runtime_error when OSMesa cannot create or bind the context.
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace juggler::render
