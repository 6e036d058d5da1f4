#include "sim/io/scene_writer.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sim/model/error.hpp"

namespace loopsim {
namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

const char* corner_name(PlotCorner c) {
  switch (c) {
    case PlotCorner::TopLeft: return "top-left";
    case PlotCorner::TopRight: return "top-right";
    case PlotCorner::BottomLeft: return "bottom-left";
    case PlotCorner::BottomRight: return "bottom-right";
  }
  return "?";
}

json actuator_json(const Scene& s) {
  const ActuatorLaw& a = s.actuator;
  json j;
  switch (a.kind) {
    case ActuatorLaw::Kind::None: j["law"] = "none"; return j;
    case ActuatorLaw::Kind::Constant:
      j["law"] = "constant";
      j["effort"] = a.constant;
      break;
    case ActuatorLaw::Kind::Csv:
      j["law"] = "csv";
      j["file"] = std::filesystem::absolute(a.csv_file).lexically_normal().string();
      break;
    case ActuatorLaw::Kind::Pd: {
      j["law"] = "pd";
      j["kp"] = a.kp;
      j["kd"] = a.kd;
      json ref;
      if (s.offset_is_home) ref["offset"] = "home";
      else ref["offset"] = a.offset;
      ref["amplitude"] = a.amplitude;
      ref["frequency"] = a.frequency;
      ref["phase"] = a.phase;
      j["reference"] = ref;
      break;
    }
  }
  j["period"] = a.period;
  return j;
}

json render_json(const RenderSettings& r) {
  json j, cam = json::object();
  if (r.camera.target) cam["target"] = vec(*r.camera.target);
  if (r.camera.distance) cam["distance"] = *r.camera.distance;
  if (r.camera.azimuth_deg) cam["azimuth_deg"] = *r.camera.azimuth_deg;
  if (r.camera.elevation_deg) cam["elevation_deg"] = *r.camera.elevation_deg;
  if (r.camera.fov_deg) cam["fov_deg"] = *r.camera.fov_deg;
  j["camera"] = cam;
  j["info"] = r.info;
  j["legend"] = r.legend;
  json plots = json::array();
  for (const PlotSettings& p : r.plots)
    plots.push_back({{"quantity", plot_quantity_name(p.quantity)}, {"corner", corner_name(p.corner)}, {"window", p.window}});
  j["plots"] = plots;
  return j;
}

}  // namespace

json scene_to_json(const Scene& s) {
  json j;
  j["name"] = s.name;
  if (!s.description.empty()) j["description"] = s.description;
  j["mechanism"] = std::filesystem::absolute(s.mechanism.file).lexically_normal().string();
  j["gravity"] = vec(s.gravity);
  j["duration"] = s.duration;
  json in;
  if (s.initial.home) {
    in["pose"] = "home";
  } else {
    const Eigen::Matrix3d& R = s.initial.pose.R;
    in["pose"] = {{"position", vec(s.initial.pose.p)},
                  {"R", {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)}}};
  }
  if (!s.initial.actuated_positions.empty()) in["actuated_positions"] = s.initial.actuated_positions;
  in["actuated_velocities"] = s.initial.actuated_velocities;
  j["initial"] = in;
  j["actuator"] = actuator_json(s);
  const SolverSettings& v = s.solver;
  j["solver"] = {{"method", method_name(v.method)},
                 {"integrator", integrator_name(v.integrator)},
                 {"dt", v.dt},
                 {"projection", v.projection},
                 {"independent_joints", v.adaptive_partition ? "adaptive" : "actuated"},
                 {"partition_search", v.partition_search},
                 {"partition_return", v.partition_return},
                 {"ictm_rcond_min", v.ictm_rcond_min},
                 {"singular_rcond_min", v.singular_rcond_min},
                 {"tol", v.tol},
                 {"on_defect", policy_name(v.on_defect)},
                 {"defect_max", v.defect_max}};
  if (v.balance_max > 0.0) j["solver"]["balance_max"] = v.balance_max;
  j["limits"] = policy_name(s.limits);
  json ode = {{"stepper", ode_stepper_name(s.ode.stepper)}, {"iterations", s.ode.iterations}, {"erp", s.ode.erp},
              {"cfm", s.ode.cfm}, {"drive", ode_drive_name(s.ode.drive)}};
  if (s.ode.dt > 0) ode["dt"] = s.ode.dt;
  j["ode"] = ode;
  j["render"] = render_json(s.render);
  return j;
}

void save_scene(const Scene& s, const std::string& path) {
  std::ofstream f(path);
  f << scene_to_json(s).dump(2) << "\n";
  f.close();
  if (!f) throw WriteError(path + ": cannot write the scene: " + std::strerror(errno));
}

}  // namespace loopsim
