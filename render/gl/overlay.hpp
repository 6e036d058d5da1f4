// The 2-D overlay drawn over the scene with Dear ImGui (its OpenGL 3 backend,
// compiled into loopsim_render so that it calls OSMesa's GL): scrolling plots
// with axes, units, a legend and current values; a status line; a key of the
// joint symbols. Everything is laid out for the frame height (sizes below are
// at 720 px and scale with it).
#pragma once

#include <string>

#include "render/gl/mechanism_view.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/postprocess.hpp"
#include "sim/model/render_settings.hpp"
#include "sim/model/scene.hpp"

struct ImDrawList;
struct ImGuiContext;
struct ImFont;

namespace loopsim::render {

// The status line's common part: "t = 1.500 s   ictm / rk4   dt = 1 ms   20836 ns/step".
std::string status_text(double t, const SolverSettings& solver, double ns_per_step);
// The same for the solver named `solver` ("general path / rk4") at step `dt`.
std::string status_text(double t, const std::string& solver, double dt, double ns_per_step);
// The general path's (a graph scene): "general path / rk4" or "general path / rk45".
std::string graph_status_text(double t, bool rk45, double dt, double ns_per_step);

struct OverlayFrame {
  std::string title;                 // first line of the status box (scene name)
  std::string status;                // second line: time, method, integrator, dt, ns/step
  const PlotHistory* plots = nullptr;
  std::string ghost;                 // joint key entry of the ghost (render --compare-ode); empty: none
};

enum class OverlayFont { Auto, Embedded };

// The overlay's three faces and their sizes in pixels.
struct OverlayFonts {
  ImFont* body = nullptr;
  ImFont* bold = nullptr;
  ImFont* small = nullptr;
  float body_px = 13, bold_px = 13, small_px = 13;
};

// The y axis a plot showed last (hysteresis of the linear axes, overlay.cpp).
struct AxisState {
  bool valid = false;
  double lo = 0, hi = 0;
};

// The data range of a linear plot from sample i0 on (its time window), robust
// to spikes (overlay.cpp); `axis` carries the hysteresis from frame to frame.
struct LinearRange {
  double lo, hi;
  bool clipped;
};
LinearRange linear_range(const Plot& p, size_t i0, AxisState& axis);  // Auto: DejaVu Sans if installed, else ImGui's own font

// Where a plot's legend rows go (overlay_plot.cpp): n rows of `row` px
// centred on the plot's height [plot_top, plot_bottom]; where they need more
// (six series in a small frame), centred on the panel's [panel_top,
// panel_bottom], closer together where even that is short. The first row's
// top and the row pitch.
struct LegendRows {
  float top, row;
};
LegendRows legend_rows(int n, float row, float plot_top, float plot_bottom, float panel_top, float panel_bottom);

class Overlay {
 public:
  Overlay(int width, int height, const MechanismLayout& view, const RenderSettings& settings,
          OverlayFont font = OverlayFont::Auto);
  ~Overlay();
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;
  // Draws into the bound framebuffer (the GL context must be current):
  // prepare() and render(false).
  void draw(const OverlayFrame& f);
  // The two halves: prepare() lays the overlay out and builds ImGui's draw
  // lists (no drawing), so that stamps() is known before the scene is drawn;
  // render() draws them. With `stamped`, the framebuffer holds stamps() in
  // white already (SceneDraw: the cached background) and only the rest of
  // each panel's interior is cleared.
  void prepare(const OverlayFrame& f);
  void render(bool stamped);
  // Rects inside the panels' interiors (top-down pixels) that render() fills
  // with opaque white: the background may hold them already.
  const std::vector<PixelRect>& stamps() const { return stamps_; }
  const std::string& font_name() const { return font_name_; }
  // The panels the last draw() covered (kept out of FXAA).
  const std::vector<PixelRect>& panels() const { return panels_; }

 private:
  int width_, height_;
  float scale_;
  const MechanismLayout& view_;
  RenderSettings settings_;
  ImGuiContext* ctx_ = nullptr;
  OverlayFonts fonts_;
  std::string font_name_;
  std::vector<PixelRect> panels_;
  std::vector<PixelRect> clears_;  // panel interiors filled by glClear (overlay.cpp: panel_fill)
  std::vector<PixelRect> stamps_;  // parts of them the background may hold
  std::vector<AxisState> axes_;  // one per plot

  // prepare()'s panels; `stack`: the next free position along each corner's
  // stack (top-left, top-right, bottom-left, bottom-right), moved past the panel.
  void draw_status(ImDrawList* dl, const OverlayFrame& f, float stack[4]);
  void draw_joint_key(ImDrawList* dl, const OverlayFrame& f, float stack[4]);
  void draw_plots(ImDrawList* dl, const OverlayFrame& f, float stack[4]);
};

}  // namespace loopsim::render
