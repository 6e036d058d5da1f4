#include "sim/render_settings.hpp"

#include <cmath>

#include "sim/json_reader.hpp"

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

namespace {

CameraSettings read_camera(JsonObject o) {
  CameraSettings c;
  if (o.has("target")) c.target = o.vec3("target");
  if (o.has("distance")) c.distance = o.positive("distance");
  if (o.has("azimuth_deg")) c.azimuth_deg = o.number("azimuth_deg");
  if (o.has("elevation_deg")) {
    c.elevation_deg = o.number("elevation_deg");
    if (std::abs(*c.elevation_deg) >= 89.0) o.fail("elevation_deg", "must lie strictly between -89 and 89");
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
  if (o.has("window")) p.window = o.positive("window");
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
