#include "render/gl/frame_draw.hpp"

#include <stdexcept>

namespace loopsim::render {

FrameDraw::FrameDraw(const MechanismDesc& mechanism, const RenderSettings& settings, const Camera& camera, int width,
                     int height, bool msaa4, bool overlay, OverlayFont font)
    : width_(width), height_(height), msaa4_(msaa4), with_overlay_(overlay), font_(font), settings_(settings),
      chain_view_(std::make_unique<MechanismView>(mechanism)), layout_(chain_view_.get()), camera_(camera) {
  init();
}

FrameDraw::FrameDraw(const GraphMechanism& mechanism, const Eigen::VectorXd& q, const RenderSettings& settings,
                     const Camera& camera, int width, int height, bool msaa4, bool overlay, OverlayFont font)
    : width_(width), height_(height), msaa4_(msaa4), with_overlay_(overlay), font_(font), settings_(settings),
      graph_view_(std::make_unique<GraphView>(mechanism, q)), layout_(graph_view_.get()), camera_(camera) {
  init();
}

void FrameDraw::init() {
  scene_ = std::make_unique<SceneDraw>(*layout_);
  if (with_overlay_) overlay_ = std::make_unique<Overlay>(width_, height_, *layout_, settings_, font_);
  make_targets();
}

FrameDraw::~FrameDraw() {
  overlay_.reset();
  scene_.reset();
  free_targets();
}

void FrameDraw::resize(int width, int height) {
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  free_targets();
  make_targets();
  if (with_overlay_) {
    overlay_.reset();
    overlay_ = std::make_unique<Overlay>(width_, height_, *layout_, settings_, font_);
  }
}

void FrameDraw::free_targets() {
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  if (colour_rb_) glDeleteRenderbuffers(1, &colour_rb_);
  if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
  fbo_ = colour_rb_ = depth_rb_ = 0;
}

void FrameDraw::make_targets() {
  if (!msaa4_) return;  // straight into the target
  const int w = width_, h = height_;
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

void FrameDraw::build(const Snapshot& s, const Snapshot* ghost, std::vector<DrawItem>& items) {
  chain_view_->build(s, items);
  if (ghost) chain_view_->build_ghost(*ghost, items, ghost_scratch_);
}

GLuint FrameDraw::draw(const std::vector<DrawItem>& items, const OverlayFrame* overlay, GLuint target,
                       bool any_target) {
  const int w = width_, h = height_;
  // the overlay is laid out first: the background can then hold its panels' interiors
  overlay_drawn_ = overlay_ && overlay;
  if (overlay_drawn_) overlay_->prepare(*overlay);
  const std::vector<PixelRect>* stamps = overlay_drawn_ && !msaa4_ ? &overlay_->stamps() : nullptr;
  glBindFramebuffer(GL_FRAMEBUFFER, msaa4_ ? fbo_ : target);
  GLuint out = scene_->draw(items, camera_, w, h, any_target && !msaa4_, stamps);
  if (msaa4_) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    out = target;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, out);
  if (overlay_drawn_) overlay_->render(stamps && scene_->stamped());
  return out;
}

const std::vector<PixelRect>& FrameDraw::overlay_panels() const {
  return overlay_drawn_ ? overlay_->panels() : no_panels_;
}

}  // namespace loopsim::render
