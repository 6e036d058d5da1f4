// The overlay (overlay.hpp): its fonts, the panels stacked in the frame's
// corners, the status box and the joint key, and the drawing of ImGui's lists
// with the panels' interiors cleared; the plots are drawn in overlay_plot.cpp.
#include "render/gl/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "render/gl/gl.hpp"
#include "render/gl/overlay_draw.hpp"

namespace loopsim::render {
namespace {

// joint key: the scene's material colours (scene_draw.cpp)
const ImU32 kJointPassive = IM_COL32(46, 87, 158, 255);
const ImU32 kJointActuated = IM_COL32(247, 117, 13, 255);
const ImU32 kGhost = IM_COL32(163, 92, 230, 255), kGhostFill = IM_COL32(163, 92, 230, 115);

const char* kDejaVu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
const char* kDejaVuBold = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";

// The rect a panel covers, a pixel beyond its outline.
PixelRect panel_rect(ImVec2 a, ImVec2 b) {
  return {int(std::floor(a.x)) - 1, int(std::floor(a.y)) - 1, int(std::ceil(b.x)) + 1, int(std::ceil(b.y)) + 1};
}

// [SECTION] joint key -------------------------------------------------------------

void draw_joint_icon(ImDrawList* dl, JointKind k, ImVec2 c, float r, ImU32 col) {
  switch (k) {
    case JointKind::Revolute:  // a pin seen from the side
      dl->AddRectFilled(ImVec2(c.x - 0.55f * r, c.y - r), ImVec2(c.x + 0.55f * r, c.y + r), col, 0.25f * r);
      break;
    case JointKind::Universal:  // crossed pins
      dl->AddRectFilled(ImVec2(c.x - r, c.y - 0.28f * r), ImVec2(c.x + r, c.y + 0.28f * r), col);
      dl->AddRectFilled(ImVec2(c.x - 0.28f * r, c.y - r), ImVec2(c.x + 0.28f * r, c.y + r), col);
      break;
    case JointKind::Spherical:  // a ball
      dl->AddCircleFilled(c, 0.85f * r, col, 20);
      break;
    case JointKind::Prismatic:  // a collar on a rod
      dl->AddLine(ImVec2(c.x - 1.2f * r, c.y), ImVec2(c.x + 1.2f * r, c.y), kAxis, 0.5f * r);
      dl->AddRectFilled(ImVec2(c.x - 0.6f * r, c.y - 0.6f * r), ImVec2(c.x + 0.6f * r, c.y + 0.6f * r), col);
      break;
  }
}

}  // namespace

// An opaque rounded panel. Its interior is not drawn by ImGui: it is recorded
// in `clears` and filled by a scissored glClear before the draw list is
// rendered (Overlay::draw), and ImGui fills only four strips along the edges
// (the rounded corners and the anti-aliased outline) through clip rects.
// ImGui's fill samples its font texture and blends every fragment: ~2 ms of
// llvmpipe per 720p frame for the panels. The clear gives the same bytes
// (white, alpha 1) on pixels at least 1.5 px inside the outline and outside
// the corner squares; the strips lie on whole pixels (the backend truncates
// clip rects), overlap the cleared rect by 2 px and not each other (a fringe
// pixel blended twice would be lighter).
void panel_fill(ImDrawList* dl, ImVec2 a, ImVec2 b, float rounding, std::vector<PixelRect>& clears) {
  const int x0 = static_cast<int>(std::ceil(a.x + 1.0f)), x1 = static_cast<int>(std::floor(b.x - 1.0f));
  const int y0 = static_cast<int>(std::ceil(a.y + rounding + 1.0f)), y1 = static_cast<int>(std::floor(b.y - rounding - 1.0f));
  if (x1 - x0 < 8 || y1 - y0 < 8) {
    dl->AddRectFilled(a, b, kPanel, rounding);
    return;
  }
  clears.push_back({x0, y0, x1, y1});
  const float X0 = float(x0 + 2), X1 = float(x1 - 2), Y0 = float(y0 + 2), Y1 = float(y1 - 2);
  const float L = std::floor(a.x) - 2, R = std::ceil(b.x) + 2, T = std::floor(a.y) - 2, B = std::ceil(b.y) + 2;
  const ImVec2 strips[4][2] = {{{L, T}, {R, Y0}}, {{L, Y1}, {R, B}}, {{L, Y0}, {X0, Y1}}, {{X1, Y0}, {R, Y1}}};
  for (const auto& c : strips) {
    dl->PushClipRect(c[0], c[1], true);
    dl->AddRectFilled(a, b, kPanel, rounding);
    dl->PopClipRect();
  }
}

std::string status_text(double t, const std::string& solver, double step, double ns_per_step) {
  char dt[32], buf[200];
  if (step >= 1e-3) std::snprintf(dt, sizeof dt, "%g ms", step * 1e3);
  else std::snprintf(dt, sizeof dt, "%g us", step * 1e6);
  std::snprintf(buf, sizeof buf, "t = %.3f s   %s   dt = %s   %.0f ns/step", t, solver.c_str(), dt, ns_per_step);
  return buf;
}

std::string graph_status_text(double t, bool rk45, double dt, double ns_per_step) {
  return status_text(t, rk45 ? "general path / rk45" : "general path / rk4", dt, ns_per_step);
}

std::string status_text(double t, const SolverSettings& solver, double ns_per_step) {
  return status_text(t, std::string(method_name(solver.method)) + " / " + integrator_name(solver.integrator), solver.dt,
                     ns_per_step);
}

Overlay::Overlay(int width, int height, const MechanismLayout& view, const RenderSettings& settings, OverlayFont font)
    : width_(width), height_(height), scale_(height / 720.0f), view_(view), settings_(settings) {
  ctx_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  io.DisplaySize = ImVec2(float(width), float(height));
  const bool dejavu = font == OverlayFont::Auto && std::filesystem::exists(kDejaVu) && std::filesystem::exists(kDejaVuBold);
  OverlayFonts f;
  if (dejavu) {
    f.body_px = std::max(10.0f, std::round(14.0f * scale_));
    f.bold_px = std::max(10.0f, std::round(15.0f * scale_));
    f.small_px = std::max(9.0f, std::round(12.5f * scale_));
    ImFontConfig cfg;
    cfg.OversampleH = 2;
    cfg.OversampleV = 1;
    f.body = io.Fonts->AddFontFromFileTTF(kDejaVu, f.body_px, &cfg);
    f.small = io.Fonts->AddFontFromFileTTF(kDejaVu, f.small_px, &cfg);
    f.bold = io.Fonts->AddFontFromFileTTF(kDejaVuBold, f.bold_px, &cfg);
    font_name_ = "DejaVu Sans";
  }
  if (!f.body || !f.small || !f.bold) {
    io.Fonts->Clear();
    ImFontConfig cfg;
    cfg.SizePixels = 13.0f * std::max(1.0f, std::round(scale_));
    f.body = f.bold = f.small = io.Fonts->AddFontDefault(&cfg);
    f.body_px = f.bold_px = f.small_px = cfg.SizePixels;
    font_name_ = "ProggyClean (embedded)";
  }
  fonts_ = f;
  scale_ = f.body_px / 14.0f;  // the layout follows the text size (14 px at 720 lines with DejaVu)
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) throw std::runtime_error("ImGui OpenGL3 backend: init failed");
}

Overlay::~Overlay() {
  ImGui::SetCurrentContext(ctx_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(ctx_);
}

void Overlay::draw(const OverlayFrame& fr) {
  prepare(fr);
  render(false);
}

void Overlay::prepare(const OverlayFrame& fr) {
  ImGui::SetCurrentContext(ctx_);
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(width_), float(height_));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  panels_.clear();
  clears_.clear();
  const float s = scale_, margin = 12 * s;
  // next free position along each corner's stack: top-left, top-right, bottom-left, bottom-right
  float stack[4] = {margin, margin, float(height_) - margin, float(height_) - margin};
  if (settings_.info && (!fr.title.empty() || !fr.status.empty())) draw_status(dl, fr, stack);
  if (settings_.legend) draw_joint_key(dl, fr, stack);
  if (fr.plots) draw_plots(dl, fr, stack);

  ImGui::Render();
  // what the background may hold already: each interior with its width cut to
  // a multiple of 64 px, so that a status line of another width seldom changes it
  stamps_ = clears_;
  for (PixelRect& r : stamps_) r.x1 = r.x0 + (r.x1 - r.x0) / 64 * 64;
  stamps_.erase(std::remove_if(stamps_.begin(), stamps_.end(), [](const PixelRect& r) { return r.x1 <= r.x0; }),
                stamps_.end());
}

// The status box, at the top of the top-left stack.
void Overlay::draw_status(ImDrawList* dl, const OverlayFrame& fr, float stack[4]) {
  const OverlayFonts& F = fonts_;
  const float s = scale_, margin = 12 * s, gap = 10 * s;
  const ImVec2 t1 = text_size(F.bold, F.bold_px, fr.title.c_str());
  const ImVec2 t2 = text_size(F.body, F.body_px, fr.status.c_str());
  const float pad = 8 * s, w = std::max(t1.x, t2.x) + 2 * pad, h = F.bold_px + F.body_px + 2 * pad + 3 * s;
  const ImVec2 a(margin, stack[0]);
  panels_.push_back(panel_rect(a, ImVec2(a.x + w, a.y + h)));
  panel_fill(dl, a, ImVec2(a.x + w, a.y + h), 6 * s, clears_);
  dl->AddRect(a, ImVec2(a.x + w, a.y + h), kBorder, 6 * s, 0, 1.0f);
  text(dl, F.bold, F.bold_px, ImVec2(a.x + pad, a.y + pad), kText, fr.title.c_str());
  text(dl, F.body, F.body_px, ImVec2(a.x + pad, a.y + pad + F.bold_px + 3 * s), kText, fr.status.c_str());
  stack[0] += h + gap;
}

// The joint key, at the bottom of the bottom-left stack: one row per joint
// kind present, its icon in each colour it appears in.
void Overlay::draw_joint_key(ImDrawList* dl, const OverlayFrame& fr, float stack[4]) {
  const OverlayFonts& F = fonts_;
  const float s = scale_, margin = 12 * s, gap = 10 * s;
  struct Row { JointKind k; const char* name; bool passive = false, actuated = false; };
  Row rows[] = {{JointKind::Revolute, "revolute"}, {JointKind::Universal, "universal"},
                {JointKind::Spherical, "spherical"}, {JointKind::Prismatic, "prismatic"}};
  int n = 0;
  for (Row& r : rows)
    for (const JointSymbol& js : view_.joints())
      if (js.kind == r.k) (js.actuated ? r.actuated : r.passive) = true;
  for (const Row& r : rows) n += (r.passive || r.actuated) ? 1 : 0;
  if (!fr.ghost.empty()) ++n;
  const float pad = 8 * s, row = F.body_px + 5 * s, icon = 0.42f * F.body_px;
  const float w = 232 * s, h = 2 * pad + row * (n + 1);
  const ImVec2 a(margin, stack[2] - h);
  panels_.push_back(panel_rect(a, ImVec2(a.x + w, a.y + h)));
  panel_fill(dl, a, ImVec2(a.x + w, a.y + h), 6 * s, clears_);
  dl->AddRect(a, ImVec2(a.x + w, a.y + h), kBorder, 6 * s, 0, 1.0f);
  float y = a.y + pad;
  text(dl, F.bold, F.bold_px, ImVec2(a.x + pad, y), kText, "Joints");
  y += row;
  for (const Row& r : rows) {
    if (!r.passive && !r.actuated) continue;
    float x = a.x + pad + icon;
    const ImVec2 c0(x, y + 0.5f * F.body_px);
    if (r.passive) draw_joint_icon(dl, r.k, c0, icon, kJointPassive);
    if (r.actuated) draw_joint_icon(dl, r.k, ImVec2(c0.x + (r.passive ? 3.0f * icon : 0.0f), c0.y), icon, kJointActuated);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s", r.name,
                  r.passive && r.actuated ? "  (orange: actuated)" : r.actuated ? "  (actuated)" : "");
    text(dl, F.body, F.body_px, ImVec2(a.x + pad + 6.5f * icon, y), kText, buf);
    y += row;
  }
  if (!fr.ghost.empty()) {  // a translucent bar in the ghost's colour
    const ImVec2 g0(a.x + pad, y + 0.5f * F.body_px - 0.6f * icon), g1(a.x + pad + 5.0f * icon, y + 0.5f * F.body_px + 0.6f * icon);
    dl->AddRectFilled(g0, g1, kGhostFill, 0.3f * icon);
    dl->AddRect(g0, g1, kGhost, 0.3f * icon, 0, 1.5f * s);
    text(dl, F.body, F.body_px, ImVec2(a.x + pad + 6.5f * icon, y), kText, fr.ghost.c_str());
  }
  stack[2] -= h + gap;
}

// The plots, each on its corner's stack: 160 px high (at 720 lines) unless a
// side's stacks would not fit between the panels above and below them: then
// all of that side's shrink.
void Overlay::draw_plots(ImDrawList* dl, const OverlayFrame& fr, float stack[4]) {
  const OverlayFonts& F = fonts_;
  const float s = scale_, margin = 12 * s, gap = 10 * s;
  const float w = 440 * s;
  float h_side[2];
  for (int side = 0; side < 2; ++side) {
    int n = 0;
    for (const Plot& p : fr.plots->plots()) n += (static_cast<int>(p.settings.corner) % 2 == side) ? 1 : 0;
    const float room = stack[2 + side] - stack[side] - gap;  // between the top and bottom stacks so far
    h_side[side] = n > 0 ? std::min(160 * s, (room - (n - 1) * gap) / n) : 160 * s;
    h_side[side] = std::max(h_side[side], 90 * s);
  }
  for (const Plot& p : fr.plots->plots()) {
    const float h = h_side[static_cast<int>(p.settings.corner) % 2];
    const int c = static_cast<int>(p.settings.corner);
    const bool right = c == 1 || c == 3, bottom = c >= 2;
    const float x = right ? float(width_) - margin - w : margin;
    const float y = bottom ? stack[c] - h : stack[c];
    panels_.push_back(panel_rect(ImVec2(x, y), ImVec2(x + w, y + h)));
    const size_t k = static_cast<size_t>(&p - fr.plots->plots().data());
    if (axes_.size() < fr.plots->plots().size()) axes_.resize(fr.plots->plots().size());
    draw_plot(dl, p, ImVec2(x, y), ImVec2(x + w, y + h), s, F, axes_[k], clears_);
    stack[c] += bottom ? -(h + gap) : (h + gap);
  }
}

void Overlay::render(bool stamped) {
  ImGui::SetCurrentContext(ctx_);
  if (!clears_.empty()) {  // the panels' interiors (panel_fill), but for what the background holds
    GLfloat clear_colour[4];
    glGetFloatv(GL_COLOR_CLEAR_VALUE, clear_colour);
    const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
    glEnable(GL_SCISSOR_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearColor(1.0f, 1.0f, 1.0f, 1.0f);  // kPanel, and the alpha ImGui's blending leaves
    for (PixelRect r : clears_) {
      if (stamped)
        for (const PixelRect& t : stamps_)
          if (t.x0 == r.x0 && t.y0 == r.y0 && t.y1 == r.y1 && t.x1 <= r.x1) r.x0 = t.x1;  // the rest right of it
      if (r.x1 <= r.x0) continue;
      glScissor(r.x0, height_ - r.y1, r.x1 - r.x0, r.y1 - r.y0);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    glClearColor(clear_colour[0], clear_colour[1], clear_colour[2], clear_colour[3]);
    if (!scissor) glDisable(GL_SCISSOR_TEST);
  }
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace loopsim::render