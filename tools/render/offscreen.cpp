// OffscreenRenderer: OSMesaCreateContextExt -> OSMesaMakeCurrent -> mjr_makeContext -> mjFB_OFFSCREEN.
#include "tools/render/offscreen.hpp"

#include <GL/osmesa.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace juggler::render {

struct OffscreenRenderer::Impl {
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> buffer;
  mjvScene scene;
  mjrContext context;
  mjvOption option;
  std::vector<unsigned char> rgb;
};

OffscreenRenderer::OffscreenRenderer(const mjModel* m, int width, int height)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  if (width > m->vis.global.offwidth || height > m->vis.global.offheight)
    throw std::runtime_error("render size " + std::to_string(width) + "x" + std::to_string(height) +
                             " exceeds the model's offscreen buffer " +
                             std::to_string(m->vis.global.offwidth) + "x" +
                             std::to_string(m->vis.global.offheight));
  impl_->gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!impl_->gl) throw std::runtime_error("OSMesa: cannot create a GL context");
  impl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(impl_->gl, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height))
    throw std::runtime_error("OSMesa: cannot make the context current");
  mjv_defaultScene(&impl_->scene);
  mjr_defaultContext(&impl_->context);
  mjv_defaultOption(&impl_->option);
  mjv_makeScene(m, &impl_->scene, 2000);
  mjr_makeContext(m, &impl_->context, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &impl_->context);
  if (impl_->context.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("MuJoCo: no offscreen buffer");
  impl_->rgb.resize(static_cast<size_t>(width) * height * 3);
}

OffscreenRenderer::~OffscreenRenderer() {
  mjr_freeContext(&impl_->context);
  mjv_freeScene(&impl_->scene);
  if (impl_->gl) OSMesaDestroyContext(impl_->gl);
}

cv::Mat OffscreenRenderer::render(const mjModel* m, mjData* d, mjvCamera& cam) {
  const mjrRect viewport = {0, 0, width_, height_};
  mjv_updateScene(m, d, &impl_->option, nullptr, &cam, mjCAT_ALL, &impl_->scene);
  mjr_render(viewport, &impl_->scene, &impl_->context);
  mjr_readPixels(impl_->rgb.data(), nullptr, viewport, &impl_->context);
  cv::Mat rgb(height_, width_, CV_8UC3, impl_->rgb.data());
  cv::Mat bgr;
  cv::flip(rgb, bgr, 0);  // GL's first row is the bottom
  cv::cvtColor(bgr, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace juggler::render
