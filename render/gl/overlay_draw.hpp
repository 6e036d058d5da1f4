// What the overlay's two files share (overlay.hpp): its style, the text
// helpers, the panels' fill and the plot panel. overlay.cpp lays the panels
// out and draws the status box and the joint key; overlay_plot.cpp draws a
// plot with its axes and legend.
#pragma once

#include <cfloat>
#include <vector>

#include <imgui.h>

#include "render/gl/overlay.hpp"

namespace loopsim::render {

// [SECTION] style ---------------------------------------------------------------

inline constexpr ImU32 kPanel = IM_COL32(255, 255, 255, 255);  // opaque: cheaper to compress than the scene through it
inline constexpr ImU32 kBorder = IM_COL32(165, 172, 184, 255);
inline constexpr ImU32 kText = IM_COL32(28, 32, 40, 255);
inline constexpr ImU32 kDim = IM_COL32(96, 102, 114, 255);
inline constexpr ImU32 kGridLine = IM_COL32(226, 229, 234, 255);
inline constexpr ImU32 kAxis = IM_COL32(130, 136, 148, 255);

inline ImVec2 text_size(ImFont* f, float px, const char* s) { return f->CalcTextSizeA(px, FLT_MAX, 0.0f, s); }

inline void text(ImDrawList* dl, ImFont* f, float px, ImVec2 p, ImU32 col, const char* s) {
  dl->AddText(f, px, p, col, s);
}

// An opaque rounded panel from a to b, its interior recorded in `clears`
// (overlay.cpp).
void panel_fill(ImDrawList* dl, ImVec2 a, ImVec2 b, float rounding, std::vector<PixelRect>& clears);

// A plot's panel from a to b at scale s: title, axes, series and legend
// (overlay_plot.cpp).
void draw_plot(ImDrawList* dl, const Plot& p, ImVec2 a, ImVec2 b, float s, const OverlayFonts& F, AxisState& axis,
               std::vector<PixelRect>& clears);

}  // namespace loopsim::render
