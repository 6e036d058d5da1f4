// One frame: the mechanism at a snapshot, anti-aliased, with the overlay on
// top, in an off-screen OSMesa context. The pixels are RGBA8, bottom row first.
// The drawing itself is FrameDraw's (frame_draw.hpp), shared with the window of
// `loopsim view`; this class adds the OSMesa context and the CPU FXAA.
//
// Anti-aliasing:
// - fxaa (default): FXAA on the CPU when the frame is finished
//   (postprocess.hpp; the frame writer does it on its worker threads), outside
//   the overlay panels, which ImGui anti-aliases itself;
// - msaa4: a 4x multisampled framebuffer resolved by a blit (true
//   multisampling; on llvmpipe it costs about 1.5x the whole frame);
// - none.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/gl/camera.hpp"
#include "render/backends/context_osmesa.hpp"
#include "render/gl/frame_draw.hpp"
#include "render/output/image.hpp"
#include "render/gl/mechanism_view.hpp"
#include "render/gl/overlay.hpp"
#include "render/output/postprocess.hpp"
#include "sim/model/render_settings.hpp"

namespace loopsim::render {

enum class Antialias { None, Fxaa, Msaa4 };
const char* antialias_name(Antialias a);
bool parse_antialias(const std::string& s, Antialias& a);

struct FrameOptions {
  int width = 1280, height = 720;
  Antialias antialias = Antialias::Fxaa;
  bool overlay = true;
  OverlayFont font = OverlayFont::Auto;
};

class FrameRenderer {
 public:
  FrameRenderer(const MechanismDesc& mechanism, const RenderSettings& settings, const Camera& camera,
                const FrameOptions& options);
  // A graph mechanism, sized at the start pose q (graph_view.hpp); its items
  // come from graph_view().build() and are drawn by draw_items() or render_items().
  FrameRenderer(const GraphMechanism& mechanism, const Eigen::VectorXd& q, const RenderSettings& settings,
                const Camera& camera, const FrameOptions& options);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // Draws and waits for the rasteriser; read_pixels() then copies the frame
  // (RGBA, bottom row first, not yet anti-aliased with fxaa) out. The frame is
  // finished in SceneDraw's working framebuffer and read from there straight
  // into the caller's buffer: no blit into OSMesa's buffer and no second copy.
  // With `ghost` (render --compare-ode: the ODE world), that snapshot is drawn
  // over the mechanism as a translucent ghost (MechanismView::build_ghost).
  void draw(const Snapshot& s, const OverlayFrame* overlay = nullptr, const Snapshot* ghost = nullptr);
  void read_pixels(std::uint8_t* rgba) const;  // width() * height() * 4 bytes
  // draw() for a list of items (and no ghost).
  void draw_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay = nullptr);
  // draw() and read_pixels() into pixels(), which stay valid until the next call.
  const std::uint8_t* render(const Snapshot& s, const OverlayFrame* overlay = nullptr, const Snapshot* ghost = nullptr);
  // The same for a list of items made by view().build() (and possibly edited).
  const std::uint8_t* render_items(const std::vector<DrawItem>& items, const OverlayFrame* overlay = nullptr);
  const std::uint8_t* pixels() const { return pixels_.data(); }
  // What finish_frame() needs besides the pixels: FXAA on or off, the overlay panels.
  bool post_fxaa() const { return options_.antialias == Antialias::Fxaa; }
  const std::vector<PixelRect>& overlay_panels() const;
  // The finished image of the last render (flipped, RGB, anti-aliased).
  Image image() const;
  int width() const { return options_.width; }
  int height() const { return options_.height; }
  const MechanismView& view() const { return draw_->view(); }  // a chain mechanism's
  const GraphView& graph_view() const { return draw_->graph_view(); }  // a graph mechanism's
  Camera& camera() { return draw_->camera(); }

 private:
  FrameOptions options_;
  OsmesaContext ctx_;
  std::unique_ptr<FrameDraw> draw_;
  std::vector<DrawItem> items_;
  unsigned frame_fbo_ = 0;  // the framebuffer the last frame was finished in
  std::vector<std::uint8_t> pixels_;
};

}  // namespace loopsim::render
