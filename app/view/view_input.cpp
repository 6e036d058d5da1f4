// loopsim view: keyboard, mouse and the ctrl-drag spring (viewer.hpp).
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

void Viewer::scroll(double dy) { draw_->camera().distance *= std::pow(0.9, dy); }

}  // namespace loopsim::view
