#include "render/gl/plot_history.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace loopsim::render {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kOdeColour = 5, kOdeColour2 = 6;  // purple and yellow of the palette: the ODE world's series
}

RenderSettings with_deviation_plot(const RenderSettings& r, bool compare_ode) {
  RenderSettings out = r;
  if (!compare_ode) return out;
  for (const PlotSettings& p : out.plots)
    if (p.quantity == PlotQuantity::Deviation) return out;
  PlotSettings dev;
  dev.quantity = PlotQuantity::Deviation;
  dev.corner = PlotCorner::BottomRight;
  dev.window = out.plots.empty() ? 5.0 : out.plots[0].window;
  out.plots.push_back(dev);
  return out;
}

PlotHistory::PlotHistory(const Scene& scene, const std::vector<PlotSettings>& settings, bool with_ode)
    : scene_(scene), with_ode_(with_ode) {
  const MechanismDesc& m = scene.mechanism;
  // units follow each actuated joint: N and mm for a slider, N m and deg for a
  // revolute; a plot whose actuators mix both names the unit in each label
  std::vector<bool> prismatic;
  for (const ChainDesc& c : m.chains) prismatic.push_back(c.joints[c.actuated_index()].type == JointType::Prismatic);
  const bool mixed = std::find(prismatic.begin(), prismatic.end(), !prismatic[0]) != prismatic.end();
  for (bool pr : prismatic) track_scale_.push_back(pr ? 1e3 : 180.0 / kPi);
  auto per_actuator = [&](Plot& p, const char* linear, const char* rotary) {
    p.unit = mixed ? std::string(linear) + ", " + rotary : prismatic[0] ? linear : rotary;
    for (size_t i = 0; i < m.chains.size(); ++i)
      p.series.push_back({mixed ? m.chains[i].name + " [" + (prismatic[i] ? linear : rotary) + "]" : m.chains[i].name, {}});
  };
  for (const PlotSettings& ps : settings) {
    Plot p;
    p.settings = ps;
    switch (ps.quantity) {
      case PlotQuantity::Effort:
        p.title = "Actuator effort";
        per_actuator(p, "N", "N m");
        break;
      case PlotQuantity::TrackingError:
        p.title = "Tracking error q - r";
        if (scene.actuator.kind == ActuatorLaw::Kind::Pd) {
          per_actuator(p, "mm", "deg");
        } else {
          p.unit = prismatic[0] ? "mm" : "deg";
          p.note = "no reference: the actuator law is not pd";
        }
        break;
      case PlotQuantity::Closure:
        p.title = "Loop-closure residual";
        p.unit = "m";
        p.log_axis = true;
        p.series.push_back({with_ode ? "minimal" : "gap", {}});
        if (with_ode) p.series.push_back({"ODE", {}, 1.0f, kOdeColour});
        break;
      case PlotQuantity::Energy:
        p.title = "Energy";
        p.unit = "J";
        p.series.push_back({"E", {}, 2.2f});
        p.series.push_back({"E0 + W", {}});
        if (with_ode) {
          p.series.push_back({"ODE E", {}, 2.2f, kOdeColour});
          p.series.push_back({"ODE E0 + W", {}, 1.0f, kOdeColour2});
        }
        break;
      case PlotQuantity::Deviation:
        p.title = "Platform deviation, ODE - minimal";
        p.unit = "m";
        p.log_axis = true;
        if (with_ode) p.series.push_back({"position", {}, 1.0f, kOdeColour});
        else p.note = "no ODE world: render with --compare-ode";
        break;
    }
    plots_.push_back(std::move(p));
  }
}

void PlotHistory::set_window(double seconds) {
  for (Plot& p : plots_) p.settings.window = seconds;
}

void PlotHistory::clear() {
  for (Plot& p : plots_) {
    p.t.clear();
    for (PlotSeries& s : p.series) s.y.clear();
  }
  have_e0_ = have_ode_e0_ = false;
}

void PlotHistory::record(const Snapshot& s, const Snapshot* ode) {
  if (with_ode_ && !ode) throw std::logic_error("PlotHistory::record: the ODE world's snapshot is missing");
  if (!have_e0_) {
    e0_ = s.energy - s.work;
    have_e0_ = true;
  }
  if (ode && !have_ode_e0_) {
    ode_e0_ = ode->energy - ode->work;
    have_ode_e0_ = true;
  }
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
      case PlotQuantity::TrackingError:
        for (size_t i = 0; i < p.series.size(); ++i)
          p.series[i].y.push_back(
              static_cast<float>(track_scale_[i] * (s.q_a[i] - scene_.actuator.reference(int(i), s.t))));
        break;
      case PlotQuantity::Closure:
        p.series[0].y.push_back(static_cast<float>(std::max(s.closure_pos, 1e-18)));
        if (ode) p.series[1].y.push_back(static_cast<float>(std::max(ode->closure_pos, 1e-18)));
        break;
      case PlotQuantity::Energy:
        p.series[0].y.push_back(static_cast<float>(s.energy));
        p.series[1].y.push_back(static_cast<float>(e0_ + s.work));
        if (ode) {
          p.series[2].y.push_back(static_cast<float>(ode->energy));
          p.series[3].y.push_back(static_cast<float>(ode_e0_ + ode->work));
        }
        break;
      case PlotQuantity::Deviation:
        p.series[0].y.push_back(static_cast<float>(std::max((s.bodies[0].x - ode->bodies[0].x).norm(), 1e-18)));
        break;
    }
  }
}

}  // namespace loopsim::render
