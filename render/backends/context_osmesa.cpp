#include "render/backends/context_osmesa.hpp"

#include <GL/osmesa.h>

#include <stdexcept>

#include "render/gl/gl.hpp"

namespace loopsim::render {

OsmesaContext::OsmesaContext(int width, int height)
    : width_(width), height_(height), buffer_(static_cast<size_t>(width) * height * 4) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("frame size must lie between 16x16 and 8192x8192");
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_) throw std::runtime_error("OSMesa: cannot create a core 3.3 context");
  make_current();
}

OsmesaContext::~OsmesaContext() {
  if (ctx_) OSMesaDestroyContext(ctx_);
}

void OsmesaContext::make_current() {
  if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw std::runtime_error("OSMesa: cannot make the context current");
}

std::string OsmesaContext::renderer() const {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + ", OpenGL " + (v ? v : "?");
}

}  // namespace loopsim::render
