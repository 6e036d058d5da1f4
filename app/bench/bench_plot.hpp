// Log-log work-precision diagrams for `loopsim bench`, drawn off-screen with
// the render module's OSMesa context and Dear ImGui (no outside plotting tool).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace loopsim {

enum class Marker { Circle, Square, Triangle, Diamond, Cross };

struct PlotSeries {
  std::string label;
  unsigned color = 0xff000000;  // ImGui ABGR (IM_COL32)
  Marker marker = Marker::Circle;
  float thickness = 1.5f;
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0; others are skipped
};

struct LogLogPlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<double> y_lines;  // horizontal reference lines (error targets)
  int width = 1100, height = 700;
};

// Writes a PNG. Throws std::runtime_error.
void write_loglog_png(const LogLogPlot& plot, const std::string& path);

unsigned plot_color(int i);  // a palette of distinguishable colours

}  // namespace loopsim
