#include "render/gl/overlay.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "render/gl/gl.hpp"

namespace loopsim::render {
namespace {

// [SECTION] style ---------------------------------------------------------------

const ImU32 kPanel = IM_COL32(255, 255, 255, 255);  // opaque: cheaper to compress than the scene through it
const ImU32 kBorder = IM_COL32(165, 172, 184, 255);
const ImU32 kText = IM_COL32(28, 32, 40, 255);
const ImU32 kDim = IM_COL32(96, 102, 114, 255);
const ImU32 kGridLine = IM_COL32(226, 229, 234, 255);
const ImU32 kAxis = IM_COL32(130, 136, 148, 255);
// series colours (Tableau 10)
const ImU32 kSeries[] = {IM_COL32(78, 121, 167, 255), IM_COL32(242, 142, 43, 255), IM_COL32(225, 87, 89, 255),
                         IM_COL32(118, 183, 178, 255), IM_COL32(89, 161, 79, 255), IM_COL32(176, 122, 161, 255),
                         IM_COL32(237, 201, 72, 255), IM_COL32(156, 117, 95, 255)};
ImU32 series_colour(const PlotSeries& se, size_t k) { return kSeries[(se.colour >= 0 ? size_t(se.colour) : k) % 8]; }
// joint key: the scene's material colours (scene_draw.cpp)
const ImU32 kJointPassive = IM_COL32(46, 87, 158, 255);
const ImU32 kJointActuated = IM_COL32(247, 117, 13, 255);
const ImU32 kGhost = IM_COL32(163, 92, 230, 255), kGhostFill = IM_COL32(163, 92, 230, 115);


const char* kDejaVu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
const char* kDejaVuBold = "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf";

ImVec2 text_size(ImFont* f, float px, const char* s) { return f->CalcTextSizeA(px, FLT_MAX, 0.0f, s); }

void text(ImDrawList* dl, ImFont* f, float px, ImVec2 p, ImU32 col, const char* s) { dl->AddText(f, px, p, col, s); }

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

// [SECTION] axes ----------------------------------------------------------------

double nice_step(double range, int target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

int decimals_for(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

// [SECTION] plot ----------------------------------------------------------------

// The y range of a linear plot: the samples inside its time window, where the
// newer half of the samples shown rules. Older samples that would stretch the
// axis beyond 3x the newer half's span (a start-up transient) are clipped one
// span beyond it, and the title says so, instead of squashing the rest; a
// recent spike shows in full. Hysteresis: the last axis stays while the range
// fills more than 40% of it and stays inside it.
}  // namespace

LinearRange linear_range(const Plot& p, size_t i0, AxisState& axis) {
  double lo = DBL_MAX, hi = -DBL_MAX, rlo = DBL_MAX, rhi = -DBL_MAX;
  const double t_half = i0 < p.t.size() ? 0.5 * (p.t[i0] + p.t.back()) : 0.0;
  for (const PlotSeries& se : p.series)
    for (size_t i = i0; i < se.y.size(); ++i) {
      const double y = se.y[i];
      lo = std::min(lo, y);
      hi = std::max(hi, y);
      if (p.t[i] >= t_half) {
        rlo = std::min(rlo, y);
        rhi = std::max(rhi, y);
      }
    }
  if (!(lo <= hi)) lo = hi = 0;
  if (!(rlo <= rhi)) rlo = lo, rhi = hi;
  const double span = std::max(rhi - rlo, 1e-4 * std::max(std::abs(rlo), std::abs(rhi)) + 1e-9);
  bool clipped = false;
  if (hi - lo > 3 * span) {
    clipped = lo < rlo - span || hi > rhi + span;
    lo = std::max(lo, rlo - span);
    hi = std::min(hi, rhi + span);
  }
  if (axis.valid && lo >= axis.lo && hi <= axis.hi && (hi - lo) > 0.4 * (axis.hi - axis.lo)) return {axis.lo, axis.hi, clipped};
  axis = {true, lo, hi};
  return {lo, hi, clipped};
}

namespace {

template <class Fonts>
void draw_plot(ImDrawList* dl, const Plot& p, ImVec2 a, ImVec2 b, float s, const Fonts& F, AxisState& axis,
               std::vector<PixelRect>& clears) {
  panel_fill(dl, a, b, 6 * s, clears);
  dl->AddRect(a, b, kBorder, 6 * s, 0, 1.0f);
  const float pad = 8 * s;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s  [%s]", p.title.c_str(), p.unit.c_str());
  text(dl, F.bold, F.bold_px, ImVec2(a.x + pad, a.y + 0.6f * pad), kText, buf);
  const float title_end = a.x + pad + text_size(F.bold, F.bold_px, buf).x;

  // the legend: swatch, label, current value (room for about 9 characters)
  float label_max = 0;
  for (const PlotSeries& se : p.series) label_max = std::max(label_max, text_size(F.body, F.body_px, se.label.c_str()).x);
  const float legend_w = std::max(138 * s, 31 * s + label_max + text_size(F.body, F.body_px, "-0.000000").x);
  float left = a.x + pad + 50 * s;
  const float right = b.x - pad - legend_w - 8 * s;
  const float top = a.y + 0.6f * pad + F.bold_px + 6 * s, bottom = b.y - pad - F.small_px - 2 * s;
  if (!p.note.empty() || p.t.empty()) {
    const char* msg = p.note.empty() ? "no samples yet" : p.note.c_str();
    text(dl, F.body, F.body_px, ImVec2(left, 0.5f * (top + bottom) - 0.5f * F.body_px), kDim, msg);
    return;
  }

  // time window and visible samples
  const double window = p.settings.window;
  const double t1 = std::max(p.t.back(), window), t0 = t1 - window;
  const size_t i0 = static_cast<size_t>(std::lower_bound(p.t.begin(), p.t.end(), t0) - p.t.begin());
  auto tr = [&](float y) { return p.log_axis ? std::log10(std::max(double(y), 1e-18)) : double(y); };
  double lo = DBL_MAX, hi = -DBL_MAX;
  bool clipped = false;
  if (p.log_axis) {
    for (const PlotSeries& se : p.series)
      for (size_t i = i0; i < se.y.size(); ++i) {
        if (!(se.y[i] > 1.5e-18f)) continue;  // exact zeros (clamped to 1e-18) do not stretch the axis
        lo = std::min(lo, tr(se.y[i]));
        hi = std::max(hi, tr(se.y[i]));
      }
    if (!(lo <= hi)) lo = hi = 0;
  } else {
    const LinearRange r = linear_range(p, i0, axis);
    lo = r.lo;
    hi = r.hi;
    clipped = r.clipped;
  }
  if (clipped) text(dl, F.small, F.small_px, ImVec2(title_end + 8 * s, a.y + 0.6f * pad + 0.5f * (F.bold_px - F.small_px)),
                    kDim, "(older peaks clipped)");
  double step;
  if (p.log_axis) {
    lo = std::floor(lo);
    hi = std::max(std::ceil(hi), lo + 2);
    step = std::max(1.0, std::ceil((hi - lo) / 4.0));
    hi = lo + step * std::ceil((hi - lo) / step);
  } else {
    const double min_range = 1e-4 * std::max(std::abs(lo), std::abs(hi)) + 1e-9;
    if (hi - lo < min_range) {
      const double c = 0.5 * (lo + hi);
      lo = c - 0.5 * min_range;
      hi = c + 0.5 * min_range;
    }
    step = nice_step(hi - lo, 4);
    lo = step * std::floor(lo / step);
    hi = step * std::ceil(hi / step);
  }
  const int dec = decimals_for(step);
  // tick labels first: the plot starts right of the widest
  std::vector<std::pair<double, std::string>> ticks;
  float label_w = 0;
  for (double v = lo; v <= hi + 0.5 * step; v += step) {
    if (p.log_axis) std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(std::lround(v)));
    else std::snprintf(buf, sizeof buf, "%.*f", dec, std::abs(v) < 0.5 * step ? 0.0 : v);
    ticks.emplace_back(v, buf);
    label_w = std::max(label_w, text_size(F.small, F.small_px, buf).x);
  }
  left = std::max(left, a.x + pad + label_w + 6 * s);
  auto X = [&](double t) { return float(left + (right - left) * (t - t0) / window); };
  auto Y = [&](double v) { return float(bottom - (bottom - top) * (v - lo) / (hi - lo)); };

  // grid, ticks and their labels
  for (const auto& [v, label] : ticks) {
    const float y = Y(v);
    dl->AddLine(ImVec2(left, y), ImVec2(right, y), kGridLine, 1.0f);
    const ImVec2 sz = text_size(F.small, F.small_px, label.c_str());
    text(dl, F.small, F.small_px, ImVec2(left - 5 * s - sz.x, y - 0.5f * sz.y), kDim, label.c_str());
  }
  const double tstep = nice_step(window, 5);
  for (double t = tstep * std::ceil(t0 / tstep - 1e-9); t <= t1 + 1e-9; t += tstep) {
    const float x = X(t);
    dl->AddLine(ImVec2(x, top), ImVec2(x, bottom), kGridLine, 1.0f);
    std::snprintf(buf, sizeof buf, "%.*f s", decimals_for(tstep), std::abs(t) < 0.5 * tstep ? 0.0 : t);
    const ImVec2 sz = text_size(F.small, F.small_px, buf);
    text(dl, F.small, F.small_px, ImVec2(x - 0.5f * sz.x, bottom + 2 * s), kDim, buf);
  }
  dl->AddRect(ImVec2(left, top), ImVec2(right, bottom), kAxis, 0.0f, 0, 1.0f);

  // the series, at most the smallest and largest sample of every 3 px column
  // (keeps spikes; llvmpipe pays per triangle), as texture-anti-aliased lines
  // of a whole pixel width
  std::vector<ImVec2> pts;
  const float bucket = 3.0f * s;
  const float thickness = std::max(1.0f, std::round(2.0f * s));
  dl->PushClipRect(ImVec2(left, top), ImVec2(right + 1, bottom + 1), true);
  for (size_t k = 0; k < p.series.size(); ++k) {
    const PlotSeries& se = p.series[k];
    pts.clear();
    for (size_t i = i0; i < se.y.size();) {
      const float x0 = X(p.t[i]);
      size_t lo_i = i, hi_i = i, j = i;
      for (; j < se.y.size() && X(p.t[j]) < x0 + bucket; ++j) {
        if (se.y[j] < se.y[lo_i]) lo_i = j;
        if (se.y[j] > se.y[hi_i]) hi_i = j;
      }
      const size_t a = std::min(lo_i, hi_i), b = std::max(lo_i, hi_i);
      pts.emplace_back(X(p.t[a]), Y(tr(se.y[a])));
      if (b != a) pts.emplace_back(X(p.t[b]), Y(tr(se.y[b])));
      i = j;
    }
    if (pts.size() == 1) pts.push_back(pts[0]);
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), series_colour(se, k), ImDrawFlags_None,
                    std::round(thickness * se.width));
  }
  dl->PopClipRect();

  // legend with current values
  const float lx = right + 12 * s, row = F.body_px + 2 * s;
  const float ly = top + std::max(0.0f, 0.5f * ((bottom - top) - row * p.series.size()));
  for (size_t k = 0; k < p.series.size(); ++k) {
    const float y = ly + row * k;
    dl->AddLine(ImVec2(lx, y + 0.55f * F.body_px), ImVec2(lx + 16 * s, y + 0.55f * F.body_px),
                series_colour(p.series[k], k), 3.0f * s);
    text(dl, F.body, F.body_px, ImVec2(lx + 21 * s, y), kText, p.series[k].label.c_str());
    const float v = p.series[k].y.back();
    if (p.log_axis) std::snprintf(buf, sizeof buf, "%.2e", v);
    else std::snprintf(buf, sizeof buf, "%.*f", std::min(dec + 1, 6), v);
    const ImVec2 sz = text_size(F.body, F.body_px, buf);
    text(dl, F.body, F.body_px, ImVec2(b.x - pad - sz.x, y), kText, buf);
  }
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

std::string status_text(double t, const SolverSettings& solver, double ns_per_step) {
  char dt[32], buf[160];
  if (solver.dt >= 1e-3) std::snprintf(dt, sizeof dt, "%g ms", solver.dt * 1e3);
  else std::snprintf(dt, sizeof dt, "%g us", solver.dt * 1e6);
  std::snprintf(buf, sizeof buf, "t = %.3f s   %s / %s   dt = %s   %.0f ns/step", t, method_name(solver.method),
                integrator_name(solver.integrator), dt, ns_per_step);
  return buf;
}

Overlay::Overlay(int width, int height, const MechanismView& view, const RenderSettings& settings, OverlayFont font)
    : width_(width), height_(height), scale_(height / 720.0f), view_(view), settings_(settings) {
  ctx_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  io.DisplaySize = ImVec2(float(width), float(height));
  const bool dejavu = font == OverlayFont::Auto && std::filesystem::exists(kDejaVu) && std::filesystem::exists(kDejaVuBold);
  Fonts f;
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
  const Fonts& F = fonts_;
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(width_), float(height_));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  panels_.clear();
  clears_.clear();
  auto panel = [this](ImVec2 a, ImVec2 b) {
    panels_.push_back({int(std::floor(a.x)) - 1, int(std::floor(a.y)) - 1, int(std::ceil(b.x)) + 1, int(std::ceil(b.y)) + 1});
  };
  const float s = scale_, margin = 12 * s, gap = 10 * s;
  // next free position along each corner's stack: top-left, top-right, bottom-left, bottom-right
  float stack[4] = {margin, margin, float(height_) - margin, float(height_) - margin};

  if (settings_.info && (!fr.title.empty() || !fr.status.empty())) {
    const ImVec2 t1 = text_size(F.bold, F.bold_px, fr.title.c_str());
    const ImVec2 t2 = text_size(F.body, F.body_px, fr.status.c_str());
    const float pad = 8 * s, w = std::max(t1.x, t2.x) + 2 * pad, h = F.bold_px + F.body_px + 2 * pad + 3 * s;
    const ImVec2 a(margin, stack[0]);
    panel(a, ImVec2(a.x + w, a.y + h));
    panel_fill(dl, a, ImVec2(a.x + w, a.y + h), 6 * s, clears_);
    dl->AddRect(a, ImVec2(a.x + w, a.y + h), kBorder, 6 * s, 0, 1.0f);
    text(dl, F.bold, F.bold_px, ImVec2(a.x + pad, a.y + pad), kText, fr.title.c_str());
    text(dl, F.body, F.body_px, ImVec2(a.x + pad, a.y + pad + F.bold_px + 3 * s), kText, fr.status.c_str());
    stack[0] += h + gap;
  }

  if (settings_.legend) {
    // one row per joint kind present: its icon in each colour it appears in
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
    panel(a, ImVec2(a.x + w, a.y + h));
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

  if (fr.plots) {
    // plots are 160 px high (at 720 lines) unless a side's stacks would not
    // fit between the panels above and below them: then all of that side's shrink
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
      panel(ImVec2(x, y), ImVec2(x + w, y + h));
      const size_t k = static_cast<size_t>(&p - fr.plots->plots().data());
      if (axes_.size() < fr.plots->plots().size()) axes_.resize(fr.plots->plots().size());
      draw_plot(dl, p, ImVec2(x, y), ImVec2(x + w, y + h), s, F, axes_[k], clears_);
      stack[c] += bottom ? -(h + gap) : (h + gap);
    }
  }

  ImGui::Render();
  // what the background may hold already: each interior with its width cut to
  // a multiple of 64 px, so that a status line of another width seldom changes it
  stamps_ = clears_;
  for (PixelRect& r : stamps_) r.x1 = r.x0 + (r.x1 - r.x0) / 64 * 64;
  stamps_.erase(std::remove_if(stamps_.begin(), stamps_.end(), [](const PixelRect& r) { return r.x1 <= r.x0; }),
                stamps_.end());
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
