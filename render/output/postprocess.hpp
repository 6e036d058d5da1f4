// The last step of a frame, on the CPU (the frame writer's worker threads):
// OpenGL's bottom-up RGBA rows become a top-down RGB image, anti-aliased with
// FXAA where asked. FXAA here costs ~3 ms of one core per 1280x720 frame;
// the same filter as a full-screen pass on llvmpipe costs ~22 ms.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace loopsim::render {

// A pixel rectangle, top-down coordinates, [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool operator==(const PixelRect& o) const { return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1; }
};

// FXAA after T. Lottes (the compact "FXAA 2" form: a luma edge test on the
// diagonal neighbours, then a blend along the edge). Only near pixels whose
// alpha flags them (scene_draw.hpp: solids and shadows; the grid and sky are
// smooth already) and outside `keep` (the overlay panels, anti-aliased by
// ImGui).
void finish_frame(const std::uint8_t* rgba_bottom_up, int width, int height, bool fxaa,
                  const std::vector<PixelRect>& keep, std::uint8_t* rgb_top_down);
// The same with rows `rgb_stride` bytes apart (at least 3 * width).
void finish_frame(const std::uint8_t* rgba_bottom_up, int width, int height, bool fxaa,
                  const std::vector<PixelRect>& keep, std::uint8_t* rgb_top_down, std::size_t rgb_stride);

}  // namespace loopsim::render
