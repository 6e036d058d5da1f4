// What a scene asks of `loopsim render` (its optional "render" section): the
// camera and the overlay plots. Plain data; render/ turns it into pixels.
//
//   "render": {
//     "camera": {"target": [0, 0, 0.55], "distance": 3.6,
//                "azimuth_deg": -60, "elevation_deg": 22, "fov_deg": 40},
//     "info": true,      // status line: time, method, integrator, dt, ns/step
//     "legend": true,    // key of the joint symbols
//     "plots": [{"quantity": "effort", "corner": "top-right", "window": 5.0}, ...]
//   }
//
// Every camera field is optional; a missing one takes the mechanism's default
// (render/gl/camera.hpp). Angles are in degrees (the field names say so): the
// azimuth turns about the world "up" axis, the elevation lifts the eye above
// the horizontal plane (planar mechanisms: above the mechanism's plane normal).
// No "plots" means no plots are drawn. With `render --compare-ode` the closure
// and energy plots show both worlds, and a deviation plot is added at the
// bottom right when the scene has none.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace loopsim {

struct CameraSettings {
  std::optional<Eigen::Vector3d> target;    // orbit centre, m
  std::optional<double> distance;           // eye to target, m
  std::optional<double> azimuth_deg;
  std::optional<double> elevation_deg;
  std::optional<double> fov_deg;            // vertical field of view
};

// The quantities a plot can show, each one time series per actuator or per term.
enum class PlotQuantity {
  Effort,         // tau_a per actuator, N (prismatic) or N m (revolute)
  TrackingError,  // q_a - reference per actuator, mm or deg (pd law only)
  Closure,        // loop-closure residual at the cut joints, m (log axis)
  Energy,         // total energy E and E(0) + actuator work, J
  Deviation,      // platform position, ODE world - minimal model, m (log axis; --compare-ode)
};
enum class PlotCorner { TopLeft, TopRight, BottomLeft, BottomRight };

struct PlotSettings {
  PlotQuantity quantity = PlotQuantity::Effort;
  PlotCorner corner = PlotCorner::TopRight;  // plots in one corner stack away from it
  double window = 5.0;                       // visible time span, s
};

struct RenderSettings {
  CameraSettings camera;
  bool info = true;
  bool legend = true;
  std::vector<PlotSettings> plots;
};

class JsonObject;
RenderSettings read_render_settings(JsonObject o);

// Why a camera value or a plot window is out of range (nullptr when it is
// not), for the scene's "render" section and for render --camera.
const char* camera_azimuth_problem(double deg);    // |azimuth| <= 360
const char* camera_elevation_problem(double deg);  // strictly between -89 and 89
const char* camera_distance_problem(double m);     // 1e-3 .. 1e4 m
const char* camera_target_problem(const Eigen::Vector3d& p);  // within 1e6 m of the origin
// 1e-3 .. 1e6 s: the time axis needs ticks that t + step can tell apart
const char* plot_window_problem(double s);

const char* plot_quantity_name(PlotQuantity q);

}  // namespace loopsim
