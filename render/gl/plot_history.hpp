// The time series behind the overlay plots (sim/model/render_settings.hpp): one
// sample per recorded snapshot, plain data, no GL.
#pragma once

#include <string>
#include <vector>

#include "sim/model/scene.hpp"
#include "sim/model/snapshot.hpp"

namespace loopsim::render {

// The plots of a run beside the ODE world (render --compare-ode, view's ODE
// ghost): the deviation is worth seeing, so a deviation plot is added in the
// bottom-right corner when the scene has none. Without the ODE world: `r`.
RenderSettings with_deviation_plot(const RenderSettings& r, bool compare_ode);

struct PlotSeries {
  std::string label;
  std::vector<float> y;  // in the plot's display unit, one per sample
  float width = 1.0f;    // line width factor (a wider line shows under one that coincides with it)
  int colour = -1;       // index into the overlay's palette; -1: the series' own index
};

struct Plot {
  PlotSettings settings;
  std::string title;  // "Actuator effort"
  std::string unit;   // "N"
  bool log_axis = false;
  std::string note;   // shown instead of data when the quantity does not apply
  std::vector<double> t;
  std::vector<PlotSeries> series;
};

class PlotHistory {
 public:
  // `scene` supplies the actuator law (references for the tracking error) and
  // the actuator names; keep it alive as long as the history. With `with_ode`
  // (render --compare-ode) the closure and energy plots get the ODE world's
  // series too and the deviation plot has data; record() then needs `ode`.
  PlotHistory(const Scene& scene, const std::vector<PlotSettings>& plots, bool with_ode = false);
  void record(const Snapshot& s, const Snapshot* ode = nullptr);
  void clear();
  void set_window(double seconds);  // every plot's visible time span
  // The ODE world was built again at the current state (its work restarts at
  // 0): its E0 + W is taken anew from the next sample.
  void rebase_ode() { have_ode_e0_ = false; }
  const std::vector<Plot>& plots() const { return plots_; }

 private:
  const Scene& scene_;
  std::vector<Plot> plots_;
  std::vector<double> track_scale_;  // per actuator: m -> mm or rad -> deg
  bool with_ode_ = false;
  bool have_e0_ = false, have_ode_e0_ = false;
  double e0_ = 0.0, ode_e0_ = 0.0;
};

}  // namespace loopsim::render
