// Work-precision plots (bench_plot.hpp): ImGui's draw lists rendered by its
// OpenGL 3 backend into an OSMesa framebuffer, then written as PNG.
#include "app/bench/bench_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include "render/backends/context_osmesa.hpp"
#include "render/gl/gl.hpp"
#include "render/output/image.hpp"

namespace loopsim {

unsigned plot_color(int i) {
  static const unsigned k[] = {
      IM_COL32(31, 119, 180, 255), IM_COL32(255, 127, 14, 255), IM_COL32(44, 160, 44, 255),
      IM_COL32(214, 39, 40, 255),  IM_COL32(148, 103, 189, 255), IM_COL32(140, 86, 75, 255),
      IM_COL32(227, 119, 194, 255), IM_COL32(127, 127, 127, 255), IM_COL32(188, 189, 34, 255),
      IM_COL32(23, 190, 207, 255), IM_COL32(0, 0, 0, 255), IM_COL32(90, 90, 200, 255)};
  return k[i % (sizeof k / sizeof k[0])];
}

namespace {

void marker(ImDrawList* dl, ImVec2 p, Marker m, unsigned col, float r) {
  switch (m) {
    case Marker::Circle: dl->AddCircle(p, r, col, 12, 1.5f); break;
    case Marker::Square: dl->AddRect(ImVec2(p.x - r, p.y - r), ImVec2(p.x + r, p.y + r), col, 0, 0, 1.5f); break;
    case Marker::Triangle:
      dl->AddTriangle(ImVec2(p.x, p.y - r * 1.2f), ImVec2(p.x - r, p.y + r * 0.8f), ImVec2(p.x + r, p.y + r * 0.8f), col, 1.5f);
      break;
    case Marker::Diamond: dl->AddQuadFilled(ImVec2(p.x, p.y - r), ImVec2(p.x + r, p.y), ImVec2(p.x, p.y + r), ImVec2(p.x - r, p.y), col); break;
    case Marker::Cross:
      dl->AddLine(ImVec2(p.x - r, p.y - r), ImVec2(p.x + r, p.y + r), col, 2.0f);
      dl->AddLine(ImVec2(p.x - r, p.y + r), ImVec2(p.x + r, p.y - r), col, 2.0f);
      break;
  }
}

std::string decade_label(int e) {
  char b[16];
  std::snprintf(b, sizeof b, "1e%d", e);
  return b;
}

// The plot's frame in pixels (left, top, right, bottom) and its axes' whole
// decades.
struct LogAxes {
  int ex0, ex1, ey0, ey1;
  float L, T, R, B;
  float X(double x) const { return L + float((std::log10(x) - ex0) / (ex1 - ex0)) * (R - L); }
  float Y(double y) const { return B - float((std::log10(y) - ey0) / (ey1 - ey0)) * (B - T); }
};

// The data range (and the targets) out to whole decades, in a W x H image.
LogAxes log_axes(const LogLogPlot& plot, int W, int H) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const PlotSeries& s : plot.series)
    for (auto [x, y] : s.points)
      if (x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y)) {
        x0 = std::min(x0, x); x1 = std::max(x1, x); y0 = std::min(y0, y); y1 = std::max(y1, y);
      }
  for (double y : plot.y_lines) { y0 = std::min(y0, y); y1 = std::max(y1, y); }
  if (!(x0 <= x1)) { x0 = 1e-3; x1 = 1; }
  if (!(y0 <= y1)) { y0 = 1e-6; y1 = 1; }
  const int ex0 = int(std::floor(std::log10(x0))), ex1 = std::max(ex0 + 1, int(std::ceil(std::log10(x1))));
  const int ey0 = int(std::floor(std::log10(y0))), ey1 = std::max(ey0 + 1, int(std::ceil(std::log10(y1))));
  const float L = 90, T = 44, R = float(W) - 330, B = float(H) - 60;
  return {ex0, ex1, ey0, ey1, L, T, R, B};
}

// The white background, the decade grid with its labels, the error targets
// and the frame.
void draw_axes(ImDrawList* dl, const LogLogPlot& plot, const LogAxes& a, int W, int H) {
  const int ex0 = a.ex0, ex1 = a.ex1, ey0 = a.ey0, ey1 = a.ey1;
  const float L = a.L, T = a.T, R = a.R, B = a.B;
  auto X = [&a](double x) { return a.X(x); };
  auto Y = [&a](double y) { return a.Y(y); };
  const unsigned black = IM_COL32(0, 0, 0, 255), grid = IM_COL32(220, 220, 220, 255), minor = IM_COL32(240, 240, 240, 255);
  dl->AddRectFilled(ImVec2(0, 0), ImVec2(float(W), float(H)), IM_COL32(255, 255, 255, 255));
  for (int e = ex0; e <= ex1; ++e) {
    for (int k = 2; k < 10 && e < ex1; ++k) dl->AddLine(ImVec2(X(k * std::pow(10.0, e)), T), ImVec2(X(k * std::pow(10.0, e)), B), minor);
    dl->AddLine(ImVec2(X(std::pow(10.0, e)), T), ImVec2(X(std::pow(10.0, e)), B), grid);
    const std::string s = decade_label(e);
    dl->AddText(ImVec2(X(std::pow(10.0, e)) - 3.5f * s.size(), B + 6), black, s.c_str());
  }
  for (int e = ey0; e <= ey1; ++e) {
    for (int k = 2; k < 10 && e < ey1; ++k) dl->AddLine(ImVec2(L, Y(k * std::pow(10.0, e))), ImVec2(R, Y(k * std::pow(10.0, e))), minor);
    dl->AddLine(ImVec2(L, Y(std::pow(10.0, e))), ImVec2(R, Y(std::pow(10.0, e))), grid);
    const std::string s = decade_label(e);
    dl->AddText(ImVec2(L - 8 - 7.0f * s.size(), Y(std::pow(10.0, e)) - 7), black, s.c_str());
  }
  for (double y : plot.y_lines) {
    dl->AddLine(ImVec2(L, Y(y)), ImVec2(R, Y(y)), IM_COL32(120, 120, 120, 255), 1.0f);
    char b[48];
    std::snprintf(b, sizeof b, "target %g m", y);
    dl->AddText(ImVec2(L + 4, Y(y) - 15), IM_COL32(90, 90, 90, 255), b);
  }
  dl->AddRect(ImVec2(L, T), ImVec2(R, B), black);
}

// The series with their markers, the title, the axis labels and the legend.
void draw_series(ImDrawList* dl, const LogLogPlot& plot, const LogAxes& a) {
  const float L = a.L, T = a.T, R = a.R, B = a.B;
  auto X = [&a](double x) { return a.X(x); };
  auto Y = [&a](double y) { return a.Y(y); };
  const unsigned black = IM_COL32(0, 0, 0, 255);
  dl->PushClipRect(ImVec2(L, T), ImVec2(R, B), true);
  for (const PlotSeries& s : plot.series) {
    std::vector<ImVec2> pts;
    for (auto [x, y] : s.points)
      if (x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y)) pts.push_back(ImVec2(X(x), Y(y)));
    if (pts.size() > 1) dl->AddPolyline(pts.data(), int(pts.size()), s.color, 0, s.thickness);
    for (const ImVec2& p : pts) marker(dl, p, s.marker, s.color, 4.0f);
  }
  dl->PopClipRect();
  dl->AddText(ImVec2(L + 150, 4), black, plot.title.c_str());
  const ImVec2 xs = ImGui::CalcTextSize(plot.x_label.c_str());
  dl->AddText(ImVec2((L + R) / 2 - xs.x / 2, B + 30), black, plot.x_label.c_str());
  // y label: written vertically is not supported by ImGui text; put it above the axis
  dl->AddText(ImVec2(8, 20), black, plot.y_label.c_str());
  // legend
  float ly = T;
  for (const PlotSeries& s : plot.series) {
    const float lx = R + 20;
    dl->AddLine(ImVec2(lx, ly + 7), ImVec2(lx + 30, ly + 7), s.color, s.thickness);
    marker(dl, ImVec2(lx + 15, ly + 7), s.marker, s.color, 4.0f);
    dl->AddText(ImVec2(lx + 38, ly), black, s.label.c_str());
    ly += 16;
  }
}

}  // namespace

void write_loglog_png(const LogLogPlot& plot, const std::string& path) {
  const int W = plot.width, H = plot.height;
  render::OsmesaContext gl(W, H);
  gl.make_current();
  ImGuiContext* ctx = ImGui::CreateContext();
  ImGui::SetCurrentContext(ctx);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  io.DisplaySize = ImVec2(float(W), float(H));
  io.DeltaTime = 1.0f / 60.0f;
  ImFontConfig cfg;
  cfg.SizePixels = 13.0f;
  io.Fonts->AddFontDefault(&cfg);
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    ImGui::DestroyContext(ctx);
    throw std::runtime_error("ImGui OpenGL3 backend: init failed");
  }
  const LogAxes a = log_axes(plot, W, H);

  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  draw_axes(dl, plot, a, W, H);
  draw_series(dl, plot, a);
  ImGui::Render();
  glViewport(0, 0, W, H);
  glClearColor(1, 1, 1, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  glFinish();
  render::Image img;
  img.width = W;
  img.height = H;
  img.rgb.resize(size_t(W) * H * 3);
  const std::uint8_t* px = gl.pixels();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) img.rgb[(size_t(y) * W + x) * 3 + c] = px[(size_t(H - 1 - y) * W + x) * 4 + c];
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(ctx);
  render::write_png(path, img);
}

}  // namespace loopsim
