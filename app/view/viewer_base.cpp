// The window, the clock and the frame loop of every loopsim view window
// (viewer_base.hpp); its outputs are in view_output.cpp.
#include "app/view/viewer_base.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "sim/io/output_file.hpp"

#include "app/cli.hpp"
#include "app/interrupt.hpp"
#include "app/view/view_panel.hpp"
#include "render/gl/camera.hpp"
#include "sim/model/error.hpp"

namespace loopsim::view {
namespace {

constexpr double kStepBudget = 0.040;  // wall seconds of stepping per frame at most

ViewerBase* self(GLFWwindow* w) { return static_cast<ViewerBase*>(glfwGetWindowUserPointer(w)); }

}  // namespace

ViewerBase::ViewerBase(const ViewOptions& o) : opt_(o) {
  paused = o.paused;
  speed = o.speed;
  show_panel = o.panel;
}

void ViewerBase::open_window(const std::string& title) {
  std::error_code ec;
  std::filesystem::create_directories(opt_.out_dir, ec);
  if (!std::filesystem::is_directory(opt_.out_dir)) throw InputError("--out: cannot create directory '" + opt_.out_dir + "'");
  window_ = std::make_unique<render::GlfwWindow>(opt_.width, opt_.height, title, 0);
  GLFWwindow* w = window_->handle();
  glfwSetWindowUserPointer(w, this);
  // ours first: ImGui's backend chains to them (and they skip what ImGui takes)
  glfwSetKeyCallback(w, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_RELEASE && !ImGui::GetIO().WantCaptureKeyboard) self(w)->key(key, mods);
  });
  glfwSetMouseButtonCallback(w, [](GLFWwindow* w, int button, int action, int mods) {
    if (action == GLFW_PRESS && ImGui::GetIO().WantCaptureMouse) return;
    const int b = button == GLFW_MOUSE_BUTTON_LEFT ? 0 : button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : 2;
    self(w)->mouse_button(b, action == GLFW_PRESS, mods);
  });
  glfwSetCursorPosCallback(w, [](GLFWwindow* w, double x, double y) { self(w)->cursor(x, y); });
  glfwSetScrollCallback(w, [](GLFWwindow* w, double, double dy) {
    if (!ImGui::GetIO().WantCaptureMouse) self(w)->scroll(dy);
  });
  IMGUI_CHECKVERSION();
  ui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(ui_);
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(w, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  wall0_ = std::chrono::steady_clock::now();
}

ViewerBase::~ViewerBase() {
  if (writer_) {
    try {
      toggle_record("");
    } catch (const std::exception&) {
    }
  }
  if (!window_) return;
  window_->make_current();
  if (ui_) {
    ImGui::SetCurrentContext(ui_);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext(ui_);
  }
  draw_.reset();
}

// The area the overlay leaves free, less the panel's column where what is
// right of it keeps at least a quarter of the frame's width.
render::Camera ViewerBase::frame_beside_panel(const render::MechanismLayout& probe, const CameraSettings& cs,
                                              const RenderSettings& rs, const Eigen::AlignedBox3d& box, int fw,
                                              int fh) const {
  render::FreeArea area = render::free_area(rs, fw, fh, true);
  int ww = fw, wh = fh;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const double px = ww > 0 ? double(fw) / ww : 1.0;  // framebuffer pixels per window unit
  const double panel_right = (kPanelLeft + kPanelWidth + 10) * px;
  if (show_panel && area.x1 - std::max(area.x0, panel_right) >= 0.25 * fw) area.x0 = std::max(area.x0, panel_right);
  return render::frame_bounds(probe, cs, box, area, fw, fh);
}

void ViewerBase::set_speed(double s) {
  if (!(s >= 1.0 / 16 - 1e-12 && s <= 16 + 1e-12)) throw InputError("speed: must lie in 1/16 .. 16");
  speed = s;
  re_anchor();
}

void ViewerBase::reset_camera() {
  draw_->camera() = home_camera_;
  follow = false;
}

double ViewerBase::view_clock() {
  if (script_ && script_->frame_clock()) return static_cast<double>(frame_) / script_->fps();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
}

void ViewerBase::re_anchor() {
  clock_anchor_ = view_clock();
  sim_anchor_ = sim_time();
  rtf_window_.clear();
}

void ViewerBase::on_stop(const std::string& message) {
  stop_message_ = message;
  paused = true;
  paused_by_stop_ = true;
  std::fprintf(stderr, "loopsim view: simulation stopped: %s (the window stays open; backspace starts again)\n",
               cli::one_line(message).c_str());
}

void ViewerBase::clear_stop() {
  stop_message_.clear();
  if (paused_by_stop_) paused = paused_by_stop_ = false;  // a start after a stop runs
}

void ViewerBase::advance(double now) {
  if (paused || stopped()) {
    re_anchor();
    return;
  }
  const double target = sim_anchor_ + speed * (now - clock_anchor_);
  const double dt = step_dt();
  const bool budget = !(script_ && script_->frame_clock());
  const auto t0 = std::chrono::steady_clock::now();
  // the frames clock has no budget: a signal ends a long frame within a step
  while (sim_time() < target - 0.5 * dt && !stopped() && !g_interrupted) {
    step_once();
    if (budget && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > kStepBudget) {
      behind_until_ = now + 1.0;
      clock_anchor_ = now;
      sim_anchor_ = sim_time();
      break;
    }
  }
  rtf_window_.emplace_back(now, sim_time());
  while (rtf_window_.size() > 2 && now - rtf_window_.front().first > 1.0) rtf_window_.pop_front();
}

std::string ViewerBase::status_tail() const {
  char status[160];
  int len = std::snprintf(status, sizeof status, "   x%.3g", speed);
  if (!paused && stats_.behind && len > 0 && len < int(sizeof status))
    len += std::snprintf(status + len, sizeof status - len, "   cannot keep up: x%.2g", stats_.rtf);
  if (paused && !stopped() && len > 0 && len < int(sizeof status)) std::snprintf(status + len, sizeof status - len, "   paused");
  if (stopped() && len > 0 && len < int(sizeof status)) std::snprintf(status + len, sizeof status - len, "   STOPPED");
  return status;
}

int ViewerBase::run() {
  InterruptGuard signals;
  auto last_frame = std::chrono::steady_clock::now();
  double fps_t0 = view_clock();
  long fps_frames = 0;
  while (!quit_ && !window_->should_close() && !g_interrupted) {
    ImGui::SetCurrentContext(ui_);
    glfwPollEvents();
    const double now = view_clock();
    if (script_) play_script(now);  // a quit ends the loop after this frame (its screenshots and dumps)
    before_steps();
    advance(now);
    // live numbers
    stats_.ns_per_step = step_count_ > 0 ? 1e9 * step_seconds_ / step_count_ : 0;
    if (rtf_window_.size() >= 2) {
      const auto &a = rtf_window_.front(), &b = rtf_window_.back();
      stats_.rtf = b.first > a.first ? (b.second - a.second) / (b.first - a.first) : 0;
    }
    stats_.behind = now < behind_until_;
    frame_stats(now);
    ++fps_frames;
    if (now - fps_t0 >= 0.5) {
      stats_.fps = fps_frames / (now - fps_t0);
      fps_t0 = now;
      fps_frames = 0;
    }
    window_->make_current();
    ImGui::SetCurrentContext(ui_);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (show_panel) draw_panel();
    ImGui::Render();
    draw_frame();
    ImGui::SetCurrentContext(ui_);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    after_draw();
    window_->swap();
    ++frame_;
    // at most fps_cap frames per second (a script's frame clock runs as fast as it draws)
    if (opt_.fps_cap > 0 && !(script_ && script_->frame_clock())) {
      const auto next = last_frame + std::chrono::duration<double>(1.0 / opt_.fps_cap);
      std::this_thread::sleep_until(next);
    }
    last_frame = std::chrono::steady_clock::now();
  }
  const std::string note = finish_run();
  if (g_interrupted) {
    std::fprintf(stderr, "loopsim view: interrupted at t = %.6f s%s\n", sim_time(), note.c_str());
    return 130;
  }
  // a scripted session is a batch run: an output it asked for and did not get is a failure
  if (script_ && write_failed_) {
    std::fprintf(stderr, "loopsim view: an output of the script could not be written (above)\n");
    return 1;
  }
  return 0;
}

// --- input ------------------------------------------------------------------

Eigen::Vector3d ViewerBase::ray_dir(double x, double y) const {
  int ww = opt_.width, wh = opt_.height;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const render::Camera& c = draw_->camera();
  const Eigen::Matrix4d vp = (c.projection(double(ww) / std::max(1, wh)) * c.view()).cast<double>();
  const Eigen::Vector4d ndc(2 * x / ww - 1, 1 - 2 * y / wh, 1, 1);
  Eigen::Vector4d p = vp.inverse() * ndc;
  return (p.head<3>() / p.w() - c.eye()).normalized();
}

void ViewerBase::write_dump(std::string text, const std::vector<Eigen::Vector3d>& points, const std::string& path) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector3d& p : points) box.extend(project(p));
  char buf[128];
  std::snprintf(buf, sizeof buf, ", \"bodies_px\": [%.1f, %.1f, %.1f, %.1f]}\n", box.min().x(), box.min().y(),
                box.max().x(), box.max().y());
  text += buf;
  try {
    write_file_atomic(path, text, true);
  } catch (const std::exception& e) {
    message_ = std::string("dump failed: ") + e.what();
    write_failed_ = true;
    std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
  }
}

Eigen::Vector2d ViewerBase::project(const Eigen::Vector3d& p) const {
  int ww = opt_.width, wh = opt_.height;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const render::Camera& c = draw_->camera();
  const Eigen::Vector4d q =
      (c.projection(double(ww) / std::max(1, wh)) * c.view()).cast<double>() * Eigen::Vector4d(p.x(), p.y(), p.z(), 1);
  return {0.5 * (q.x() / q.w() + 1) * ww, 0.5 * (1 - q.y() / q.w()) * wh};
}

void ViewerBase::key(int k, int mods) {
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
  } else if (k == GLFW_KEY_TAB) {
    show_panel = !show_panel;
  } else if (k == GLFW_KEY_P) {
    screenshot("");
  } else if (k == GLFW_KEY_V) {
    toggle_record("");
  } else if (k == GLFW_KEY_Q && ctrl) {
    quit();
  }
}

void ViewerBase::mouse_button(int button, bool press, int) { drag_button_ = press ? button : -1; }

void ViewerBase::cursor(double x, double y) {
  const double dx = x - mouse_x_, dy = y - mouse_y_;
  mouse_x_ = x;
  mouse_y_ = y;
  render::Camera& c = draw_->camera();
  if (drag_button_ == 0) {  // orbit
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

// each wheel step 10% nearer or farther, within the distances a scene's camera may have
void ViewerBase::scroll(double dy) {
  double& d = draw_->camera().distance;
  d = std::clamp(d * std::pow(0.9, dy), 1e-3, 1e4);
}

void ViewerBase::resize(int width, int height) {
  glfwSetWindowSize(window_->handle(), width, height);
  for (int i = 0; i < 100; ++i) {  // the server answers asynchronously
    int w, h;
    window_->framebuffer_size(w, h);
    if (w == width && h == height) return;
    glfwWaitEventsTimeout(0.01);
  }
}

// --- the script -------------------------------------------------------------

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

std::string under(const std::string& dir, const std::string& name) {
  return name.empty() || name[0] == '/' ? name : dir + "/" + name;
}

void ViewerBase::play_script(double now) {
  while (const ScriptEvent* e = script_->next_due(now)) play(script_->action(*e));
}

void ViewerBase::play(const ScriptAction& a) {
  const int mods = a.ctrl ? GLFW_MOD_CONTROL : 0;
  const std::string file = under(opt_.out_dir, a.name);
  if (a.what == "set") apply_set(a.field);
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

}  // namespace loopsim::view
