// Off-screen OpenGL context on OSMesa (Mesa's llvmpipe: no display, no GPU).
// The default framebuffer is a client RGBA8 buffer, bottom row first, with a
// 24-bit depth and 8-bit stencil buffer. Core profile 3.3 or later.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

typedef struct osmesa_context* OSMesaContext;

namespace loopsim::render {

class OsmesaContext {
 public:
  OsmesaContext(int width, int height);
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void make_current();
  int width() const { return width_; }
  int height() const { return height_; }
  // The default framebuffer's pixels, RGBA8, row 0 = bottom; valid after glFinish.
  const std::uint8_t* pixels() const { return buffer_.data(); }
  std::string renderer() const;  // GL_RENDERER and GL_VERSION

 private:
  OSMesaContext ctx_ = nullptr;
  int width_, height_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace loopsim::render
