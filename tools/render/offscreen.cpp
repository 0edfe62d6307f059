// OffscreenContext: OSMesaCreateContextExt -> OSMesaMakeCurrent; MuJoCo's context is made on it afterwards.
#include "tools/render/offscreen.hpp"

#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

namespace juggler::render {

struct OffscreenContext::Impl {
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> buffer;
};

OffscreenContext::OffscreenContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  impl_->gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!impl_->gl) throw std::runtime_error("OSMesa: cannot create a GL context");
  impl_->buffer.resize(static_cast<size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(impl_->gl, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(impl_->gl);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
}

OffscreenContext::~OffscreenContext() {
  if (impl_->gl) OSMesaDestroyContext(impl_->gl);
}

}  // namespace juggler::render
