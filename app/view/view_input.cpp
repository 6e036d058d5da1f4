// loopsim view on a chain scene: its keys, the ctrl-drag spring (viewer.hpp),
// and the panel's and the script's fields; the keys, mouse and script events
// of every window are viewer_base.cpp's.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>

#include "app/view/viewer.hpp"

namespace loopsim::view {

// The spring of a ctrl-drag: f = k (cursor point - grabbed point), held over the frame's steps.
void Viewer::before_steps() {
  if (!perturbing_) return;
  const BodyState& p = snap_.bodies[0];
  const Eigen::Vector3d com = running_.mechanism.platform.com;
  const Eigen::Vector3d world = p.x + p.q * (anchor_body_ - com);
  Eigen::Vector3d f = spring_k_ * (grab_target_ - world);
  if (draw_->view().planar()) f.z() = 0;
  PlatformWrench w;
  w.force = f;
  w.point = anchor_body_;
  sim_->set_platform_wrench(w);
}

void Viewer::key(int k, int mods) {
  if (k == GLFW_KEY_F) follow = !follow;
  else if (k == GLFW_KEY_S && (mods & GLFW_MOD_CONTROL)) save_scene("");
  else ViewerBase::key(k, mods);
}

void Viewer::mouse_button(int button, bool press, int mods) {
  ViewerBase::mouse_button(button, press, mods);
  if (!press) {
    if (perturbing_) sim_->set_platform_wrench({});
    perturbing_ = false;
    return;
  }
  if (button != 0 || !(mods & GLFW_MOD_CONTROL)) return;
  // ctrl + left: grab the platform where the ray meets its plane, within its extent
  const render::Camera& c = draw_->camera();
  const Eigen::Vector3d e = c.eye(), d = ray_dir(mouse_x_, mouse_y_);
  const BodyState& p = snap_.bodies[0];
  const Eigen::Vector3d n = p.q * Eigen::Vector3d::UnitZ();
  double reach = 0.05;
  for (const Eigen::Vector3d& end : snap_.chain_ends) reach = std::max(reach, 1.25 * (end - p.x).norm());
  const double dn = d.dot(n);
  const double t = std::abs(dn) > 1e-6 ? (p.x - e).dot(n) / dn : (p.x - e).dot(d);
  const Eigen::Vector3d hit = e + t * d;
  if (t <= 0 || (hit - p.x).norm() > reach) return;
  anchor_body_ = p.q.conjugate() * (hit - p.x) + running_.mechanism.platform.com;
  const Eigen::Vector3d forward = (c.target - e).normalized();
  grab_depth_ = (hit - e).dot(forward);
  grab_target_ = hit;
  perturbing_ = true;
  drag_button_ = -1;  // not a camera drag
}

void Viewer::cursor(double x, double y) {
  if (!perturbing_) return ViewerBase::cursor(x, y);
  mouse_x_ = x;
  mouse_y_ = y;
  const render::Camera& c = draw_->camera();
  const Eigen::Vector3d e = c.eye(), d = ray_dir(x, y), forward = (c.target - e).normalized();
  grab_target_ = e + d * (grab_depth_ / std::max(1e-6, d.dot(forward)));
}

// --- the panel's and the script's fields --------------------------------------

ScriptScene Viewer::script_scene() const { return {sim_->dof(), !tuned.actuator.csv_t.empty()}; }

void Viewer::apply_set(const FieldValue& f) { apply_field(*this, f); }

void set_field(Viewer& v, const std::string& name, const nlohmann::json& value, const std::string& where) {
  apply_field(v, check_field(name, value, v.script_scene(), where + ": field '" + name + "'"));
}

// A checked value (check_field) into the tuned scene or the viewer.
void apply_field(Viewer& v, const FieldValue& f) {
  const std::string& base = f.base;
  Scene& s = v.tuned;
  ActuatorLaw& law = s.actuator;
  const int n = v.sim().dof();
  auto slot = [&](std::vector<double>& vec) -> double& {
    if (static_cast<int>(vec.size()) != n) vec.assign(n, 0.0);
    return vec[f.index];
  };
  bool law_field = true;
  if (base == "law") {
    const std::string& k = f.word;
    const ActuatorLaw::Kind was = law.kind;
    law.kind = k == "pd" ? ActuatorLaw::Kind::Pd : k == "none" ? ActuatorLaw::Kind::None
               : k == "csv" ? ActuatorLaw::Kind::Csv : ActuatorLaw::Kind::Constant;
    // manual efforts start at the static holding efforts of the current pose
    // (gravity's load), so that the mechanism does not fall the moment
    // "manual" is chosen; where the actuators cannot hold it, at the efforts
    // the law held last
    if (law.kind == ActuatorLaw::Kind::Constant && was != ActuatorLaw::Kind::Constant) {
      std::vector<double> hold = v.sim().holding_efforts();
      if (static_cast<int>(hold.size()) != n) hold = v.snapshot().tau_a;
      law.constant = static_cast<int>(hold.size()) == n ? hold : std::vector<double>(n, 0.0);
    }
    if (law.kind == ActuatorLaw::Kind::Constant && static_cast<int>(law.constant.size()) != n) law.constant.assign(n, 0.0);
  } else if (base == "kp") {
    law.kp = f.number;
  } else if (base == "kd") {
    law.kd = f.number;
  } else if (base == "frequency") {
    law.frequency = f.number;
  } else if (base == "offset") {
    slot(law.offset) = f.number;
    s.offset_is_home = false;
  } else if (base == "amplitude") {
    slot(law.amplitude) = f.number;
  } else if (base == "phase") {
    slot(law.phase) = f.number;
  } else if (base == "effort") {
    slot(law.constant) = f.number;
  } else {
    law_field = false;
    if (base == "method") parse_method(f.word, s.solver.method);
    else if (base == "integrator") parse_integrator(f.word, s.solver.integrator);
    else if (base == "dt") s.solver.dt = f.number;
    else if (base == "projection") s.solver.projection = f.flag;
    else if (base == "independent") s.solver.adaptive_partition = f.word == "adaptive";
    else if (base == "gravity") s.gravity[f.index] = f.number;
    else if (base == "ode") v.ode_on = f.flag;
    else if (base == "ode.stepper") parse_ode_stepper(f.word, s.ode.stepper);
    else if (base == "ode.erp") s.ode.erp = f.number;
    else if (base == "ode.cfm") s.ode.cfm = f.number;
    else if (base == "ode.dt") s.ode.dt = f.number;
    else if (base == "speed") v.set_speed(f.number);
    else if (base == "plot_window") v.plot_window = f.number;
    else if (base == "follow") v.follow = f.flag;
    else if (base == "panel") v.show_panel = f.flag;
    else if (base == "camera.azimuth") v.camera().azimuth_deg = f.number;
    else if (base == "camera.elevation") v.camera().elevation_deg = f.number;
    else if (base == "camera.distance") v.camera().distance = f.number;
  }
  if (law_field) v.law_changed();
}

}  // namespace loopsim::view
