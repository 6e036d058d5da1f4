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
    : options_(options), ctx_(options.width, options.height), view_(mechanism), camera_(camera) {
  scene_ = std::make_unique<SceneDraw>(view_);
  if (options_.overlay) overlay_ = std::make_unique<Overlay>(options_.width, options_.height, view_, settings, options_.font);
  make_targets();
}

FrameRenderer::~FrameRenderer() {
  ctx_.make_current();
  overlay_.reset();
  scene_.reset();
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &colour_rb_);
  glDeleteRenderbuffers(1, &depth_rb_);
}

void FrameRenderer::make_targets() {
  if (options_.antialias != Antialias::Msaa4) return;  // fxaa, none: straight into OSMesa's buffer
  const int w = options_.width, h = options_.height;
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &colour_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, colour_rb_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_rb_);
  glGenRenderbuffers(1, &depth_rb_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH24_STENCIL8, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("the 4x multisampled framebuffer is incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

const std::uint8_t* FrameRenderer::render(const Snapshot& s, const OverlayFrame* overlay, const Snapshot* ghost) {
  view_.build(s, items_);
  if (ghost) view_.build_ghost(*ghost, items_, ghost_scratch_);
  return render_items(items_, overlay);
}

const std::uint8_t* FrameRenderer::render_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay) {
  ctx_.make_current();
  const int w = options_.width, h = options_.height;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);  // 0: OSMesa's own buffer
  scene_->draw(items, camera_, w, h);
  if (options_.antialias == Antialias::Msaa4) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  overlay_drawn_ = overlay_ && overlay;
  if (overlay_drawn_) overlay_->draw(*overlay);
  glFinish();
  return ctx_.pixels();
}

const std::vector<PixelRect>& FrameRenderer::overlay_panels() const {
  return overlay_drawn_ ? overlay_->panels() : no_panels_;
}

Image FrameRenderer::image() const {
  Image im;
  im.width = options_.width;
  im.height = options_.height;
  im.rgb.resize(static_cast<size_t>(im.width) * im.height * 3);
  finish_frame(ctx_.pixels(), im.width, im.height, post_fxaa(), overlay_panels(), im.rgb.data());
  return im;
}

}  // namespace loopsim::render
