#include "render/backends/frame_renderer.hpp"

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

FrameRenderer::FrameRenderer(const GraphMechanism& mechanism, const Eigen::VectorXd& q, const RenderSettings& settings,
                             const Camera& camera, const FrameOptions& options)
    : options_(options), ctx_(options.width, options.height) {
  draw_ = std::make_unique<FrameDraw>(mechanism, q, settings, camera, options.width, options.height,
                                      options.antialias == Antialias::Msaa4, options.overlay, options.font);
}

FrameRenderer::~FrameRenderer() {
  ctx_.make_current();
  draw_.reset();
}

void FrameRenderer::draw(const Snapshot& s, const OverlayFrame* overlay, const Snapshot* ghost) {
  draw_->build(s, ghost, items_);
  draw_items(items_, overlay);
}

void FrameRenderer::draw_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay) {
  ctx_.make_current();
  frame_fbo_ = draw_->draw(items, overlay, 0, true);
  glFinish();
}

void FrameRenderer::read_pixels(std::uint8_t* rgba) const {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, frame_fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, options_.width, options_.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
}

const std::uint8_t* FrameRenderer::render(const Snapshot& s, const OverlayFrame* overlay, const Snapshot* ghost) {
  draw_->build(s, ghost, items_);
  return render_items(items_, overlay);
}

const std::uint8_t* FrameRenderer::render_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay) {
  draw_items(items, overlay);
  pixels_.resize(static_cast<size_t>(options_.width) * options_.height * 4);
  read_pixels(pixels_.data());
  return pixels_.data();
}

const std::vector<PixelRect>& FrameRenderer::overlay_panels() const { return draw_->overlay_panels(); }

Image FrameRenderer::image() const {
  Image im;
  im.width = options_.width;
  im.height = options_.height;
  im.rgb.resize(static_cast<size_t>(im.width) * im.height * 3);
  finish_frame(pixels_.data(), im.width, im.height, post_fxaa(), overlay_panels(), im.rgb.data());
  return im;
}

}  // namespace loopsim::render
