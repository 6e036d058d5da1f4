#include "render/plot_history.hpp"

#include <algorithm>
#include <cmath>

namespace loopsim::render {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

PlotHistory::PlotHistory(const Scene& scene, const std::vector<PlotSettings>& settings) : scene_(scene) {
  const MechanismDesc& m = scene.mechanism;
  const ChainDesc& c0 = m.chains[0];
  const bool prismatic = c0.joints[c0.actuated_index()].type == JointType::Prismatic;
  for (const PlotSettings& ps : settings) {
    Plot p;
    p.settings = ps;
    switch (ps.quantity) {
      case PlotQuantity::Effort:
        p.title = "Actuator effort";
        p.unit = prismatic ? "N" : "N m";
        for (const ChainDesc& c : m.chains) p.series.push_back({c.name, {}});
        break;
      case PlotQuantity::TrackingError:
        p.title = "Tracking error q - r";
        p.unit = prismatic ? "mm" : "deg";
        if (scene.actuator.kind == ActuatorLaw::Kind::Pd)
          for (const ChainDesc& c : m.chains) p.series.push_back({c.name, {}});
        else
          p.note = "no reference: the actuator law is not pd";
        break;
      case PlotQuantity::Closure:
        p.title = "Loop-closure residual";
        p.unit = "m";
        p.log_axis = true;
        p.series.push_back({"gap", {}});
        break;
      case PlotQuantity::Energy:
        p.title = "Energy";
        p.unit = "J";
        p.series.push_back({"E", {}, 2.2f});
        p.series.push_back({"E0 + W", {}});
        break;
    }
    plots_.push_back(std::move(p));
  }
}

void PlotHistory::clear() {
  for (Plot& p : plots_) {
    p.t.clear();
    for (PlotSeries& s : p.series) s.y.clear();
  }
  have_e0_ = false;
}

void PlotHistory::record(const Snapshot& s) {
  if (!have_e0_) {
    e0_ = s.energy - s.work;
    have_e0_ = true;
  }
  const MechanismDesc& m = scene_.mechanism;
  const ChainDesc& c0 = m.chains[0];
  const bool prismatic = c0.joints[c0.actuated_index()].type == JointType::Prismatic;
  for (Plot& p : plots_) {
    if (p.series.empty()) continue;
    // keep a little more than the visible window
    if (p.t.size() > 4096 && s.t - p.t[p.t.size() / 2] > 1.5 * p.settings.window) {
      const size_t cut = p.t.size() / 2;
      p.t.erase(p.t.begin(), p.t.begin() + cut);
      for (PlotSeries& se : p.series) se.y.erase(se.y.begin(), se.y.begin() + cut);
    }
    p.t.push_back(s.t);
    switch (p.settings.quantity) {
      case PlotQuantity::Effort:
        for (size_t i = 0; i < p.series.size(); ++i) p.series[i].y.push_back(static_cast<float>(s.tau_a[i]));
        break;
      case PlotQuantity::TrackingError: {
        const double k = prismatic ? 1e3 : 180.0 / kPi;
        for (size_t i = 0; i < p.series.size(); ++i)
          p.series[i].y.push_back(static_cast<float>(k * (s.q_a[i] - scene_.actuator.reference(int(i), s.t))));
        break;
      }
      case PlotQuantity::Closure:
        p.series[0].y.push_back(static_cast<float>(std::max(s.closure_pos, 1e-18)));
        break;
      case PlotQuantity::Energy:
        p.series[0].y.push_back(static_cast<float>(s.energy));
        p.series[1].y.push_back(static_cast<float>(e0_ + s.work));
        break;
    }
  }
}

}  // namespace loopsim::render
