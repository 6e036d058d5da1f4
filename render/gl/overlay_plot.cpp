// The overlay's plots (overlay_draw.hpp): a panel with the title and unit,
// a y axis (linear, robust to spikes, or log), a scrolling time axis, the
// series at most two samples per 3 px column, and a legend with the current
// values.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "render/gl/overlay_draw.hpp"

namespace loopsim::render {
namespace {

// series colours (Tableau 10)
const ImU32 kSeries[] = {IM_COL32(78, 121, 167, 255), IM_COL32(242, 142, 43, 255), IM_COL32(225, 87, 89, 255),
                         IM_COL32(118, 183, 178, 255), IM_COL32(89, 161, 79, 255), IM_COL32(176, 122, 161, 255),
                         IM_COL32(237, 201, 72, 255), IM_COL32(156, 117, 95, 255)};
ImU32 series_colour(const PlotSeries& se, size_t k) { return kSeries[(se.colour >= 0 ? size_t(se.colour) : k) % 8]; }

// [SECTION] axes ----------------------------------------------------------------

double nice_step(double range, int target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

int decimals_for(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

// Where a plot's parts go in its panel, and the ranges of its axes.
struct PlotArea {
  float left, right, top, bottom;  // the plot's frame
  double t0, t1, window;           // the time axis, s
  double lo, hi, step;             // the y axis (log: in decades) and its tick step
  int dec;                         // decimals of the y tick labels
  float X(double t) const { return float(left + (right - left) * (t - t0) / window); }
  float Y(double v) const { return float(bottom - (bottom - top) * (v - lo) / (hi - lo)); }
};

// A sample as plotted: its log10 on a log axis.
double plotted(const Plot& p, float y) { return p.log_axis ? std::log10(std::max(double(y), 1e-18)) : double(y); }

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

// The y range of the samples from i0 on into [lo, hi]; true when older peaks
// are clipped (linear_range).
bool data_range(const Plot& p, size_t i0, AxisState& axis, double& lo, double& hi) {
  lo = DBL_MAX;
  hi = -DBL_MAX;
  bool clipped = false;
  if (p.log_axis) {
    for (const PlotSeries& se : p.series)
      for (size_t i = i0; i < se.y.size(); ++i) {
        if (!(se.y[i] > 1.5e-18f)) continue;  // exact zeros (clamped to 1e-18) do not stretch the axis
        lo = std::min(lo, plotted(p, se.y[i]));
        hi = std::max(hi, plotted(p, se.y[i]));
      }
    if (!(lo <= hi)) lo = hi = 0;
  } else {
    const LinearRange r = linear_range(p, i0, axis);
    lo = r.lo;
    hi = r.hi;
    clipped = r.clipped;
  }
  return clipped;
}

// The y axis rounded out to whole ticks: decades, or a nice step.
void round_axis(const Plot& p, PlotArea& g) {
  double& lo = g.lo;
  double& hi = g.hi;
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
  g.step = step;
  g.dec = decimals_for(step);
}

// The y ticks and their labels; returns the widest label's width.
float y_ticks(const Plot& p, const PlotArea& g, const OverlayFonts& F,
              std::vector<std::pair<double, std::string>>& ticks) {
  char buf[96];
  const double lo = g.lo, hi = g.hi, step = g.step;
  const int dec = g.dec;
  float label_w = 0;
  for (double v = lo; v <= hi + 0.5 * step; v += step) {
    if (p.log_axis) std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(std::lround(v)));
    else std::snprintf(buf, sizeof buf, "%.*f", dec, std::abs(v) < 0.5 * step ? 0.0 : v);
    ticks.emplace_back(v, buf);
    label_w = std::max(label_w, text_size(F.small, F.small_px, buf).x);
  }
  return label_w;
}

// The grid, the ticks of both axes and their labels, the frame.
void draw_axes(ImDrawList* dl, const PlotArea& g, const std::vector<std::pair<double, std::string>>& ticks, float s,
               const OverlayFonts& F) {
  char buf[96];
  const float left = g.left, right = g.right, top = g.top, bottom = g.bottom;
  const double t0 = g.t0, t1 = g.t1;
  for (const auto& [v, label] : ticks) {
    const float y = g.Y(v);
    dl->AddLine(ImVec2(left, y), ImVec2(right, y), kGridLine, 1.0f);
    const ImVec2 sz = text_size(F.small, F.small_px, label.c_str());
    text(dl, F.small, F.small_px, ImVec2(left - 5 * s - sz.x, y - 0.5f * sz.y), kDim, label.c_str());
  }
  const double tstep = nice_step(g.window, 5);
  for (double t = tstep * std::ceil(t0 / tstep - 1e-9); t <= t1 + 1e-9; t += tstep) {
    const float x = g.X(t);
    dl->AddLine(ImVec2(x, top), ImVec2(x, bottom), kGridLine, 1.0f);
    std::snprintf(buf, sizeof buf, "%.*f s", decimals_for(tstep), std::abs(t) < 0.5 * tstep ? 0.0 : t);
    const ImVec2 sz = text_size(F.small, F.small_px, buf);
    text(dl, F.small, F.small_px, ImVec2(x - 0.5f * sz.x, bottom + 2 * s), kDim, buf);
  }
  dl->AddRect(ImVec2(left, top), ImVec2(right, bottom), kAxis, 0.0f, 0, 1.0f);
}

// The series, at most the smallest and largest sample of every 3 px column
// (keeps spikes; llvmpipe pays per triangle), as texture-anti-aliased lines
// of a whole pixel width.
void draw_series(ImDrawList* dl, const Plot& p, size_t i0, const PlotArea& g, float s) {
  const float left = g.left, right = g.right, top = g.top, bottom = g.bottom;
  std::vector<ImVec2> pts;
  const float bucket = 3.0f * s;
  const float thickness = std::max(1.0f, std::round(2.0f * s));
  dl->PushClipRect(ImVec2(left, top), ImVec2(right + 1, bottom + 1), true);
  for (size_t k = 0; k < p.series.size(); ++k) {
    const PlotSeries& se = p.series[k];
    pts.clear();
    for (size_t i = i0; i < se.y.size();) {
      const float x0 = g.X(p.t[i]);
      size_t lo_i = i, hi_i = i, j = i;
      for (; j < se.y.size() && g.X(p.t[j]) < x0 + bucket; ++j) {
        if (se.y[j] < se.y[lo_i]) lo_i = j;
        if (se.y[j] > se.y[hi_i]) hi_i = j;
      }
      const size_t a = std::min(lo_i, hi_i), b = std::max(lo_i, hi_i);
      pts.emplace_back(g.X(p.t[a]), g.Y(plotted(p, se.y[a])));
      if (b != a) pts.emplace_back(g.X(p.t[b]), g.Y(plotted(p, se.y[b])));
      i = j;
    }
    if (pts.size() == 1) pts.push_back(pts[0]);
    dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), series_colour(se, k), ImDrawFlags_None,
                    std::round(thickness * se.width));
  }
  dl->PopClipRect();
}

// The legend with current values; their right edge at x_end, their rows
// within the panel's y_lo .. y_hi (legend_rows).
void draw_legend(ImDrawList* dl, const Plot& p, const PlotArea& g, float x_end, float y_lo, float y_hi, float s,
                 const OverlayFonts& F) {
  char buf[96];
  const int dec = g.dec;
  const float lx = g.right + 12 * s;
  const LegendRows rows =
      legend_rows(static_cast<int>(p.series.size()), F.body_px + 2 * s, g.top, g.bottom, y_lo, y_hi);
  const float ly = rows.top, row = rows.row;
  for (size_t k = 0; k < p.series.size(); ++k) {
    const float y = ly + row * k;
    dl->AddLine(ImVec2(lx, y + 0.55f * F.body_px), ImVec2(lx + 16 * s, y + 0.55f * F.body_px),
                series_colour(p.series[k], k), 3.0f * s);
    text(dl, F.body, F.body_px, ImVec2(lx + 21 * s, y), kText, p.series[k].label.c_str());
    const float v = p.series[k].y.back();
    if (p.log_axis) std::snprintf(buf, sizeof buf, "%.2e", v);
    else std::snprintf(buf, sizeof buf, "%.*f", std::min(dec + 1, 6), v);
    const ImVec2 sz = text_size(F.body, F.body_px, buf);
    text(dl, F.body, F.body_px, ImVec2(x_end - sz.x, y), kText, buf);
  }
}

}  // namespace

LegendRows legend_rows(int n, float row, float plot_top, float plot_bottom, float panel_top, float panel_bottom) {
  float top = plot_top, bottom = plot_bottom;
  if (row * n > bottom - top) {
    top = panel_top;
    bottom = panel_bottom;
    row = std::min(row, (bottom - top) / std::max(1, n));
  }
  return {top + std::max(0.0f, 0.5f * ((bottom - top) - row * n)), row};
}

void draw_plot(ImDrawList* dl, const Plot& p, ImVec2 a, ImVec2 b, float s, const OverlayFonts& F, AxisState& axis,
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
  PlotArea g{left, right, top, bottom, t0, t1, window, 0, 0, 0, 0};
  const bool clipped = data_range(p, i0, axis, g.lo, g.hi);
  if (clipped) text(dl, F.small, F.small_px, ImVec2(title_end + 8 * s, a.y + 0.6f * pad + 0.5f * (F.bold_px - F.small_px)),
                    kDim, "(older peaks clipped)");
  round_axis(p, g);
  // tick labels first: the plot starts right of the widest
  std::vector<std::pair<double, std::string>> ticks;
  const float label_w = y_ticks(p, g, F, ticks);
  g.left = std::max(left, a.x + pad + label_w + 6 * s);
  draw_axes(dl, g, ticks, s, F);
  draw_series(dl, p, i0, g, s);
  // the legend may reach up beside the title where the title leaves room
  const float legend_top = title_end + 8 * s < g.right + 12 * s ? a.y + 0.5f * pad : top;
  draw_legend(dl, p, g, b.x - pad, legend_top, b.y - 0.5f * pad, s, F);
}

}  // namespace loopsim::render
