#include "render/frame_renderer.hpp"

#include <stdexcept>

namespace loopsim::render {

const char* antialias_name(Antialias a) {
  switch (a) {
    case Antialias::None: return "none";
    case Antialias::Fxaa: return "fxaa";
    case Antialias::Msaa4: return "msaa4";
  }
  return "?";
}

bool parse_antialias(const std::string& s, Antialias& a) {
  if (s == "none") a = Antialias::None;
  else if (s == "fxaa") a = Antialias::Fxaa;
  else if (s == "msaa4" || s == "msaa") a = Antialias::Msaa4;
  else return false;
  return true;
}

FrameRenderer::FrameRenderer(const MechanismDesc& mechanism, const RenderSettings& settings, const Camera& camera,
                             const FrameOptions& options)
    : options_(options), ctx_(options.width, options.height) {
  draw_ = std::make_unique<FrameDraw>(mechanism, settings, camera, options.width, options.height,
                                      options.antialias == Antialias::Msaa4, options.overlay, options.font);
}

FrameRenderer::~FrameRenderer() {
  ctx_.make_current();
  draw_.reset();
}

const std::uint8_t* FrameRenderer::render(const Snapshot& s, const OverlayFrame* overlay, const Snapshot* ghost) {
  draw_->build(s, ghost, items_);
  return render_items(items_, overlay);
}

const std::uint8_t* FrameRenderer::render_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay) {
  ctx_.make_current();
  draw_->draw(items, overlay, 0);  // 0: OSMesa's own buffer
  glFinish();
  return ctx_.pixels();
}

const std::vector<PixelRect>& FrameRenderer::overlay_panels() const { return draw_->overlay_panels(); }

Image FrameRenderer::image() const {
  Image im;
  im.width = options_.width;
  im.height = options_.height;
  im.rgb.resize(static_cast<size_t>(im.width) * im.height * 3);
  finish_frame(ctx_.pixels(), im.width, im.height, post_fxaa(), overlay_panels(), im.rgb.data());
  return im;
}

}  // namespace loopsim::render
