#include "sim/model/render_settings.hpp"

#include <cmath>

#include "sim/io/json_reader.hpp"

namespace loopsim {

const char* plot_quantity_name(PlotQuantity q) {
  switch (q) {
    case PlotQuantity::Effort: return "effort";
    case PlotQuantity::TrackingError: return "tracking_error";
    case PlotQuantity::Closure: return "closure";
    case PlotQuantity::Energy: return "energy";
    case PlotQuantity::Deviation: return "deviation";
  }
  return "?";
}

const char* camera_azimuth_problem(double deg) {
  return std::abs(deg) <= 360.0 ? nullptr : "must lie between -360 and 360 degrees";
}
const char* camera_elevation_problem(double deg) {
  return std::abs(deg) < 89.0 ? nullptr : "must lie strictly between -89 and 89 degrees";
}
const char* camera_distance_problem(double m) {
  return m >= 1e-3 && m <= 1e4 ? nullptr : "must lie between 1e-3 and 1e4 m";
}
const char* camera_target_problem(const Eigen::Vector3d& p) {
  return p.cwiseAbs().maxCoeff() <= 1e6 ? nullptr : "must lie within 1e6 m of the origin";
}
const char* plot_window_problem(double s) {
  return s >= 1e-3 && s <= 1e6 ? nullptr : "must lie between 1e-3 and 1e6 s";
}

namespace {

CameraSettings read_camera(JsonObject o) {
  CameraSettings c;
  if (o.has("target")) {
    c.target = o.vec3("target");
    if (const char* why = camera_target_problem(*c.target)) o.fail("target", why);
  }
  if (o.has("distance")) {
    c.distance = o.number("distance");
    if (const char* why = camera_distance_problem(*c.distance)) o.fail("distance", why);
  }
  if (o.has("azimuth_deg")) {
    c.azimuth_deg = o.number("azimuth_deg");
    if (const char* why = camera_azimuth_problem(*c.azimuth_deg)) o.fail("azimuth_deg", why);
  }
  if (o.has("elevation_deg")) {
    c.elevation_deg = o.number("elevation_deg");
    if (const char* why = camera_elevation_problem(*c.elevation_deg)) o.fail("elevation_deg", why);
  }
  if (o.has("fov_deg")) {
    c.fov_deg = o.number("fov_deg");
    if (!(*c.fov_deg >= 5.0 && *c.fov_deg <= 120.0)) o.fail("fov_deg", "must lie between 5 and 120");
  }
  o.finish();
  return c;
}

PlotSettings read_plot(JsonObject o) {
  PlotSettings p;
  const std::string q = o.string("quantity");
  if (q == "effort") p.quantity = PlotQuantity::Effort;
  else if (q == "tracking_error") p.quantity = PlotQuantity::TrackingError;
  else if (q == "closure") p.quantity = PlotQuantity::Closure;
  else if (q == "energy") p.quantity = PlotQuantity::Energy;
  else if (q == "deviation") p.quantity = PlotQuantity::Deviation;
  else o.fail("quantity", "unknown plot quantity '" + q + "' (effort, tracking_error, closure, energy, deviation)");
  const std::string c = o.string("corner", "top-right");
  if (c == "top-left") p.corner = PlotCorner::TopLeft;
  else if (c == "top-right") p.corner = PlotCorner::TopRight;
  else if (c == "bottom-left") p.corner = PlotCorner::BottomLeft;
  else if (c == "bottom-right") p.corner = PlotCorner::BottomRight;
  else o.fail("corner", "unknown corner '" + c + "' (top-left, top-right, bottom-left, bottom-right)");
  if (o.has("window")) {
    p.window = o.number("window");
    if (const char* why = plot_window_problem(p.window)) o.fail("window", why);
  }
  o.finish();
  return p;
}

}  // namespace

RenderSettings read_render_settings(JsonObject o) {
  RenderSettings r;
  if (o.has("camera")) r.camera = read_camera(o.object("camera"));
  r.info = o.boolean("info", r.info);
  r.legend = o.boolean("legend", r.legend);
  if (o.has("plots"))
    for (JsonObject& p : o.objects("plots")) r.plots.push_back(read_plot(p));
  o.finish();
  return r;
}

}  // namespace loopsim
