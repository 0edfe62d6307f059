// Offscreen MuJoCo rendering through OSMesa (no display): one context, RGB frames as cv::Mat (BGR).
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace juggler::render {

//! An OSMesa GL context with MuJoCo's rendering context on its offscreen buffer. One per thread.
class OffscreenRenderer {
 public:
  //! Creates the context for `m`; width/height must not exceed the model's offwidth/offheight.
  //! Throws std::runtime_error when OSMesa or the buffer size fails.
  OffscreenRenderer(const mjModel* m, int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  //! Renders the state in `d` from `cam` and returns the image (BGR, top row first).
  cv::Mat render(const mjModel* m, mjData* d, mjvCamera& cam);

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
};

}  // namespace juggler::render
