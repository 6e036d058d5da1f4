// The drawing of one frame, shared by every front end (render's OSMesa buffer,
// view's window): the mechanism's items (mechanism_view.hpp for a chain
// mechanism, graph_view.hpp for a graph mechanism), the scene
// (scene_draw.hpp), an optional ghost and the overlay, into the framebuffer
// that is bound when draw() is called. Holds GL objects of the context that is
// current at construction; only the context differs between front ends.
//
// Anti-aliasing here is true multisampling only (msaa4: a 4x multisampled
// framebuffer resolved by a blit into the target); FXAA is a CPU pass on the
// finished pixels (postprocess.hpp) that the front end applies.
#pragma once

#include <memory>
#include <vector>

#include "render/gl/camera.hpp"
#include "render/gl/gl.hpp"
#include "render/gl/graph_view.hpp"
#include "render/gl/mechanism_view.hpp"
#include "render/gl/overlay.hpp"
#include "render/output/postprocess.hpp"
#include "render/gl/scene_draw.hpp"
#include "sim/model/render_settings.hpp"

namespace loopsim::render {

class FrameDraw {
 public:
  FrameDraw(const MechanismDesc& mechanism, const RenderSettings& settings, const Camera& camera, int width,
            int height, bool msaa4, bool overlay, OverlayFont font = OverlayFont::Auto);
  // A graph mechanism, sized at the start pose q (GraphView).
  FrameDraw(const GraphMechanism& mechanism, const Eigen::VectorXd& q, const RenderSettings& settings,
            const Camera& camera, int width, int height, bool msaa4, bool overlay, OverlayFont font = OverlayFont::Auto);
  ~FrameDraw();
  FrameDraw(const FrameDraw&) = delete;
  FrameDraw& operator=(const FrameDraw&) = delete;

  // A new frame size (a resized window): the overlay is laid out anew.
  void resize(int width, int height);
  // The items of snapshot `s` (and of the ghost, translucent) into `items`
  // (a chain mechanism; a graph mechanism's come from graph_view().build()).
  void build(const Snapshot& s, const Snapshot* ghost, std::vector<DrawItem>& items);
  // Draws `items` and the overlay into framebuffer `target` (0: the context's
  // own). With `any_target`, the frame may instead be finished in an internal
  // framebuffer (SceneDraw's working one: no full-frame blit), to be read back
  // from there. Returns the framebuffer that holds the frame (bound on return).
  GLuint draw(const std::vector<DrawItem>& items, const OverlayFrame* overlay, GLuint target = 0,
              bool any_target = false);
  // The panels the last draw() covered with the overlay (kept out of FXAA).
  const std::vector<PixelRect>& overlay_panels() const;

  int width() const { return width_; }
  int height() const { return height_; }
  bool msaa4() const { return msaa4_; }
  const MechanismView& view() const { return *chain_view_; }  // a chain mechanism's
  const GraphView& graph_view() const { return *graph_view_; }  // a graph mechanism's
  const MechanismLayout& layout() const { return *layout_; }    // either
  Camera& camera() { return camera_; }
  const Camera& camera() const { return camera_; }

 private:
  void init();
  void make_targets();
  void free_targets();
  int width_, height_;
  bool msaa4_, with_overlay_;
  OverlayFont font_;
  RenderSettings settings_;
  std::unique_ptr<MechanismView> chain_view_;
  std::unique_ptr<GraphView> graph_view_;
  const MechanismLayout* layout_;
  Camera camera_;
  std::unique_ptr<SceneDraw> scene_;
  std::unique_ptr<Overlay> overlay_;
  GLuint fbo_ = 0, colour_rb_ = 0, depth_rb_ = 0;
  bool overlay_drawn_ = false;
  std::vector<PixelRect> no_panels_;
  std::vector<DrawItem> ghost_scratch_;
};

}  // namespace loopsim::render
