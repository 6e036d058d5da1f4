// loopsim view: keyboard, mouse and the ctrl-drag spring (viewer.hpp), and
// the script's events and the panel's fields through the same handlers.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>

#include "app/view/viewer.hpp"

namespace loopsim::view {

// The spring of a ctrl-drag: f = k (cursor point - grabbed point), held over the frame's steps.
void Viewer::update_perturbation() {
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

Eigen::Vector3d Viewer::ray_dir(double x, double y) const {
  int ww = opt_.width, wh = opt_.height;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const render::Camera& c = draw_->camera();
  const Eigen::Matrix4d vp = (c.projection(double(ww) / std::max(1, wh)) * c.view()).cast<double>();
  const Eigen::Vector4d ndc(2 * x / ww - 1, 1 - 2 * y / wh, 1, 1);
  Eigen::Vector4d p = vp.inverse() * ndc;
  return (p.head<3>() / p.w() - c.eye()).normalized();
}

Eigen::Vector2d Viewer::project(const Eigen::Vector3d& p) const {
  int ww = opt_.width, wh = opt_.height;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const render::Camera& c = draw_->camera();
  const Eigen::Vector4d q =
      (c.projection(double(ww) / std::max(1, wh)) * c.view()).cast<double>() * Eigen::Vector4d(p.x(), p.y(), p.z(), 1);
  return {0.5 * (q.x() / q.w() + 1) * ww, 0.5 * (1 - q.y() / q.w()) * wh};
}

void Viewer::key(int k, int mods) {
  const bool ctrl = mods & GLFW_MOD_CONTROL;
  if (k == GLFW_KEY_SPACE) {
    if (!stopped()) paused = !paused;
    re_anchor();
  } else if (k == GLFW_KEY_RIGHT) {
    if (paused) step_one_period();
  } else if (k == GLFW_KEY_BACKSPACE) {
    restart();
  } else if (k == GLFW_KEY_LEFT_BRACKET) {
    set_speed(std::max(1.0 / 16, speed / 2));
  } else if (k == GLFW_KEY_RIGHT_BRACKET) {
    set_speed(std::min(16.0, speed * 2));
  } else if (k == GLFW_KEY_R && !ctrl) {
    reset_camera();
  } else if (k == GLFW_KEY_F) {
    follow = !follow;
  } else if (k == GLFW_KEY_TAB) {
    show_panel = !show_panel;
  } else if (k == GLFW_KEY_P) {
    screenshot("");
  } else if (k == GLFW_KEY_V) {
    toggle_record("");
  } else if (k == GLFW_KEY_S && ctrl) {
    save_scene("");
  } else if (k == GLFW_KEY_Q && ctrl) {
    quit();
  }
}

void Viewer::mouse_button(int button, bool press, int mods) {
  if (!press) {
    if (perturbing_) sim_->set_platform_wrench({});
    perturbing_ = false;
    drag_button_ = -1;
    return;
  }
  drag_button_ = button;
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
  const double dx = x - mouse_x_, dy = y - mouse_y_;
  mouse_x_ = x;
  mouse_y_ = y;
  render::Camera& c = draw_->camera();
  if (perturbing_) {
    const Eigen::Vector3d e = c.eye(), d = ray_dir(x, y), forward = (c.target - e).normalized();
    grab_target_ = e + d * (grab_depth_ / std::max(1e-6, d.dot(forward)));
  } else if (drag_button_ == 0) {  // orbit
    c.azimuth_deg -= 0.3 * dx;
    c.elevation_deg = std::clamp(c.elevation_deg + 0.3 * dy, -89.0, 89.0);
  } else if (drag_button_ == 1 || drag_button_ == 2) {  // pan in the view plane
    const Eigen::Vector3d forward = (c.target - c.eye()).normalized();
    const Eigen::Vector3d right = forward.cross(c.up()).normalized(), up = right.cross(forward);
    const double k = 2.0 * c.distance * std::tan(0.5 * c.fov_deg * M_PI / 180) / std::max(1, opt_.height);
    c.target += k * (-dx * right + dy * up);
    follow = false;
  }
}

void Viewer::resize(int width, int height) {
  glfwSetWindowSize(window_->handle(), width, height);
  for (int i = 0; i < 100; ++i) {  // the server answers asynchronously
    int w, h;
    window_->framebuffer_size(w, h);
    if (w == width && h == height) return;
    glfwWaitEventsTimeout(0.01);
  }
}

// each wheel step 10% nearer or farther, within the distances a scene's camera may have
void Viewer::scroll(double dy) {
  double& d = draw_->camera().distance;
  d = std::clamp(d * std::pow(0.9, dy), 1e-3, 1e4);
}

// --- the script's events and the panel's fields ----------------------------

int key_code(const std::string& k) {
  if (k == "space") return GLFW_KEY_SPACE;
  if (k == "right") return GLFW_KEY_RIGHT;
  if (k == "backspace") return GLFW_KEY_BACKSPACE;
  if (k == "[") return GLFW_KEY_LEFT_BRACKET;
  if (k == "]") return GLFW_KEY_RIGHT_BRACKET;
  if (k == "tab") return GLFW_KEY_TAB;
  if (k.size() == 1 && k[0] >= 'a' && k[0] <= 'z') return GLFW_KEY_A + (k[0] - 'a');
  return -1;
}

ScriptScene Viewer::script_scene() const { return {sim_->dof(), !tuned.actuator.csv_t.empty()}; }

void Viewer::play_script(double now) {
  while (const ScriptEvent* e = script_->next_due(now)) play(script_->action(*e));
}

void Viewer::play(const ScriptAction& a) {
  const int mods = a.ctrl ? GLFW_MOD_CONTROL : 0;
  const std::string file = a.name.empty() || a.name[0] == '/' ? a.name : opt_.out_dir + "/" + a.name;
  if (a.what == "set") apply_field(*this, a.field);
  else if (a.what == "key") key(key_code(a.name), mods);
  else if (a.what == "mouse") {
    Eigen::Vector2d p(a.x, a.y);
    if (a.world) p += project(Eigen::Vector3d(a.w[0], a.w[1], a.w[2]));
    cursor(p.x(), p.y());
    if (a.name != "move") mouse_button(a.button, a.name == "press", mods);
  } else if (a.what == "scroll") scroll(a.y);
  else if (a.what == "restart") restart();
  else if (a.what == "resize") resize(static_cast<int>(a.x), static_cast<int>(a.y));
  else if (a.what == "quit") quit();
  else if (a.what == "screenshot") screenshot(file);
  else if (a.what == "save") save_scene(file);
  else if (a.what == "dump") write_state(file);
  else if (a.what == "record") toggle_record(file);
}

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
