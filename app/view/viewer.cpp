#include "app/view/viewer.hpp"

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

#include "app/interrupt.hpp"
#include "app/view/view_panel.hpp"
#include "render/gl/camera.hpp"
#include "render/gl/motion_bounds.hpp"
#include "sim/model/error.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim::view {
namespace {

constexpr double kStepBudget = 0.040;  // wall seconds of stepping per frame at most

Viewer* self(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }


}  // namespace

Viewer::Viewer(const ViewOptions& o) : opt_(o) {
  tuned = load_scene(o.scene_file);
  cli::apply_solver_flags(o.solver, tuned);
  cli::apply_ode_flags(o.ode, tuned);
  if (o.camera_given) cli::apply_camera_flag(o.camera, tuned.render.camera);
  ode_on = o.ode.compare;
  paused = o.paused;
  speed = o.speed;
  show_panel = o.panel;
  // the scene, the first state and the whole script before the window: bad
  // input is exit 2 without a flash of a window
  sim_ = make_simulation(tuned, cli::simd_from_environment());
  if (!o.script.empty()) script_ = std::make_unique<Script>(o.script, script_scene());
  std::error_code ec;
  std::filesystem::create_directories(opt_.out_dir, ec);
  if (!std::filesystem::is_directory(opt_.out_dir)) throw InputError("--out: cannot create directory '" + opt_.out_dir + "'");
  window_ = std::make_unique<render::GlfwWindow>(o.width, o.height, "loopsim view - " + tuned.name, 0);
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
  start();
  home_camera_ = draw_->camera();
}

Viewer::~Viewer() {
  if (writer_) {
    try {
      toggle_record("");
    } catch (const std::exception&) {
    }
  }
  window_->make_current();
  ImGui::SetCurrentContext(ui_);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext(ui_);
  draw_.reset();
}

// The camera that frames the box of the motion (its first seconds: at most
// 1 s of wall time ahead) in the part of the window the overlay and the panel
// leave free, as `loopsim render` frames its frames, from the scene's
// direction. A scene's target and distance place the mechanism in render's
// frame, which has no panel, so they count here only when --camera gives them.
render::Camera Viewer::default_camera(const render::MechanismView& probe, int fw, int fh) const {
  CameraSettings cs = running_.render.camera;
  if (!opt_.camera_given) {
    cs.target.reset();
    cs.distance.reset();
  }
  render::Camera cam = render::make_camera(probe, cs);
  if (cs.target && cs.distance) return cam;
  Eigen::AlignedBox3d box;
  try {
    std::unique_ptr<Simulation> ahead = make_simulation(running_, cli::simd_from_environment());
    const double fps = 60.0;
    const long n_frames = static_cast<long>(std::min(running_.duration, 1e4) * fps) + 1;
    box = render::motion_bounds(*ahead, probe, fps, n_frames, render::view_basis(cam), 1.0);
  } catch (const SimulationError&) {  // the run itself stops and says why
  }
  render::FreeArea area = render::free_area(render_settings_, fw, fh, true);
  int ww = fw, wh = fh;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  const double px = ww > 0 ? double(fw) / ww : 1.0;  // framebuffer pixels per window unit
  const double panel_right = (kPanelLeft + kPanelWidth + 10) * px;
  if (show_panel && area.x1 - std::max(area.x0, panel_right) >= 0.25 * fw) area.x0 = std::max(area.x0, panel_right);
  return render::frame_bounds(probe, cs, box, area, fw, fh);
}

// A run from the scene's start with the tuned settings. Bad tuned settings
// (a dt that does not divide the control period, ...) keep the old run and say why.
void Viewer::start() {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<OdeComparison> ode;
  try {
    Scene s = tuned;
    if (ode_on) (void)ode_step(s, "ode.dt");
    sim = !sim_started_ && sim_ ? std::move(sim_) : make_simulation(s, cli::simd_from_environment());
    if (ode_on) ode = std::make_unique<OdeComparison>(*sim);
  } catch (const std::exception& e) {
    if (!sim_) throw;
    message_ = std::string("restart refused: ") + e.what();
    return;
  }
  sim_started_ = true;
  ode_.reset();
  sim_ = std::move(sim);
  ode_ = std::move(ode);
  running_ = sim_->scene();
  running_ode_ = ode_on;
  tuned.actuator = running_.actuator;  // offsets filled at assembly
  stop_message_.clear();
  message_.clear();
  if (paused_by_stop_) paused = paused_by_stop_ = false;  // a start after a stop runs
  window_->make_current();
  render_settings_ = render::with_deviation_plot(running_.render, running_ode_);
  if (!draw_started_) plot_window = render_settings_.plots.empty() ? 5.0 : render_settings_.plots[0].window;
  for (PlotSettings& p : render_settings_.plots) p.window = plot_window;
  int fw = opt_.width, fh = opt_.height;
  window_->framebuffer_size(fw, fh);
  const render::Camera cam = draw_ ? draw_->camera() : render::Camera{};
  render::MechanismView probe(running_.mechanism);
  draw_ = std::make_unique<render::FrameDraw>(running_.mechanism, render_settings_,
                                              draw_started_ ? cam : default_camera(probe, fw, fh),
                                              std::max(16, fw), std::max(16, fh), opt_.msaa4, true);
  draw_started_ = true;
  history_ = std::make_unique<render::PlotHistory>(sim_->scene(), render_settings_.plots, running_ode_);
  spring_k_ = 100.0 * total_mass(running_.mechanism);
  perturbing_ = false;
  sim_->set_platform_wrench({});
  if (!opt_.csv.empty()) {
    csv_.reset();
    csv_ = std::make_unique<TrajectoryCsv>(opt_.csv, sim_->dof(), sim_->body_names(), false);
  }
  sim_->observe(snap_);
  if (ode_) ode_->world().observe(ode_snap_);
  e0_ = snap_.energy - snap_.work;
  history_->record(snap_, ode_ ? &ode_snap_ : nullptr);
  overlay_.title = running_.name + "  -  " + running_.mechanism.name;
  overlay_.plots = history_->plots().empty() ? nullptr : history_.get();
  overlay_.ghost = running_ode_ ? "ODE world (ghost)" : "";
  step_seconds_ = 0;
  step_count_ = 0;
  rtf_window_.clear();
  re_anchor();
}

void Viewer::restart() { start(); }

bool Viewer::restart_pending() const { return !restart_reason().empty(); }

std::string Viewer::restart_reason() const {
  const SolverSettings &a = tuned.solver, &b = running_.solver;
  std::string r;
  auto add = [&r](bool differs, const char* what) {
    if (differs) r += (r.empty() ? "" : ", ") + std::string(what);
  };
  add(a.method != b.method, "method");
  add(a.integrator != b.integrator, "integrator");
  add(a.dt != b.dt, "dt");
  add(a.projection != b.projection, "projection");
  add(a.adaptive_partition != b.adaptive_partition, "independent coordinates");
  add(tuned.gravity != running_.gravity, "gravity");
  add(ode_on != running_ode_, "ODE world");
  const OdeSettings &p = tuned.ode, &q = running_.ode;
  add(running_ode_ && (p.stepper != q.stepper || p.erp != q.erp || p.cfm != q.cfm || p.dt != q.dt ||
                       p.iterations != q.iterations), "ODE settings");
  return r;
}

void Viewer::law_changed() {
  if (stopped()) return;  // the next start takes the tuned law
  try {
    sim_->set_actuator_law(tuned.actuator);  // at a control instant the effort is the new law's at once
  } catch (const SimulationError& e) {
    on_stop(e.what());
    return;
  }
  sim_->observe(snap_);  // the effort held from now
  running_.actuator = sim_->scene().actuator;
  // the ODE world runs its own copy of the law (drive "law"): it starts again
  // beside the minimal model at the current state
  if (ode_ && running_.ode.drive == OdeDrive::Law) {
    ode_ = std::make_unique<OdeComparison>(*sim_);
    ode_->world().observe(ode_snap_);
    history_->rebase_ode();
    message_ = "law changed: the ODE world starts again at the current state";
  }
}

void Viewer::set_speed(double s) {
  if (!(s >= 1.0 / 16 - 1e-12 && s <= 16 + 1e-12)) throw InputError("speed: must lie in 1/16 .. 16");
  speed = s;
  re_anchor();
}

void Viewer::reset_camera() {
  draw_->camera() = home_camera_;
  follow = false;
}

render::Camera& Viewer::camera() { return draw_->camera(); }

double Viewer::view_clock() {
  if (script_ && script_->frame_clock()) return static_cast<double>(frame_) / script_->fps();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
}

void Viewer::re_anchor() {
  clock_anchor_ = view_clock();
  sim_anchor_ = sim_->time();
  rtf_window_.clear();
}

void Viewer::on_stop(const std::string& message) {
  stop_message_ = message;
  paused = true;
  paused_by_stop_ = true;
  std::fprintf(stderr, "loopsim view: simulation stopped: %s (the window stays open; backspace starts again)\n",
               cli::one_line(message).c_str());
}

void Viewer::step_once() {
  // a CSV row is written when its state is left: its effort column is then the
  // effort held from it (a law changed at that instant included)
  if (csv_) csv_->write(snap_);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim_->step();
  } catch (const SimulationError& e) {
    on_stop(e.what());
    return;
  }
  step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++step_count_;
  if (ode_) ode_->follow();
  sim_->observe(snap_);  // the plots and the CSV see every step
  if (ode_ && ode_->aligned()) ode_->world().observe(ode_snap_);
  history_->record(snap_, ode_ ? &ode_snap_ : nullptr);
}

void Viewer::step_one_period() {
  if (stopped()) return;
  const double period = running_.actuator.kind == ActuatorLaw::Kind::None ? running_.solver.dt : running_.actuator.period;
  const long n = std::max(1L, std::lround(period / running_.solver.dt));
  for (long i = 0; i < n && !stopped() && !g_interrupted; ++i) step_once();
  re_anchor();
}

void Viewer::advance(double now) {
  if (paused || stopped()) {
    re_anchor();
    return;
  }
  const double target = sim_anchor_ + speed * (now - clock_anchor_);
  const double dt = running_.solver.dt;
  const bool budget = !(script_ && script_->frame_clock());
  const auto t0 = std::chrono::steady_clock::now();
  // the frames clock has no budget: a signal ends a long frame within a step
  while (sim_->time() < target - 0.5 * dt && !stopped() && !g_interrupted) {
    step_once();
    if (budget && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > kStepBudget) {
      behind_until_ = now + 1.0;
      clock_anchor_ = now;
      sim_anchor_ = sim_->time();
      break;
    }
  }
  rtf_window_.emplace_back(now, sim_->time());
  while (rtf_window_.size() > 2 && now - rtf_window_.front().first > 1.0) rtf_window_.pop_front();
}

void Viewer::draw_frame() {
  int fw, fh;
  window_->framebuffer_size(fw, fh);
  if (fw < 16 || fh < 16) return;  // minimised
  draw_->resize(fw, fh);
  if (follow) draw_->camera().target = snap_.bodies[0].x;
  history_->set_window(plot_window);
  draw_->build(snap_, ode_ ? &ode_snap_ : nullptr, items_);
  if (perturbing_) {  // the spring, from the grabbed point to the cursor, lifted towards the eye out of the plate
    const render::Camera& c = draw_->camera();
    const BodyState& p = snap_.bodies[0];
    const Eigen::Vector3d lift = 0.02 * c.distance * (c.eye() - c.target).normalized();
    const Eigen::Vector3d a = p.x + p.q * (anchor_body_ - running_.mechanism.platform.com) + lift, b = grab_target_ + lift;
    const double r = 0.004 * c.distance;
    items_.push_back({render::Shape::Cylinder, render::Material::Actuated, render::cylinder_between(a, b, r)});
    Eigen::Matrix4f ball = Eigen::Matrix4f::Identity();  // unit sphere (meshes.hpp) of radius 2.5 r at the cursor
    ball.topLeftCorner<3, 3>() *= static_cast<float>(2.5 * r);
    ball.topRightCorner<3, 1>() = b.cast<float>();
    items_.push_back({render::Shape::Sphere, render::Material::Actuated, ball});
  }
  char status[160];
  int len = std::snprintf(status, sizeof status, "   x%.3g", speed);
  if (!paused && stats_.behind && len > 0 && len < int(sizeof status))
    len += std::snprintf(status + len, sizeof status - len, "   cannot keep up: x%.2g", stats_.rtf);
  if (paused && !stopped() && len > 0 && len < int(sizeof status)) std::snprintf(status + len, sizeof status - len, "   paused");
  if (stopped() && len > 0 && len < int(sizeof status)) std::snprintf(status + len, sizeof status - len, "   STOPPED");
  overlay_.status = render::status_text(snap_.t, running_.solver, stats_.ns_per_step) + status;
  draw_->draw(items_, &overlay_, 0);
}

int Viewer::run() {
  InterruptGuard signals;
  auto last_frame = std::chrono::steady_clock::now();
  double fps_t0 = view_clock();
  long fps_frames = 0;
  while (!quit_ && !window_->should_close() && !g_interrupted) {
    ImGui::SetCurrentContext(ui_);
    glfwPollEvents();
    const double now = view_clock();
    if (script_) play_script(now);  // a quit ends the loop after this frame (its screenshots and dumps)
    update_perturbation();
    advance(now);
    // live numbers
    stats_.ns_per_step = step_count_ > 0 ? 1e9 * step_seconds_ / step_count_ : 0;
    if (rtf_window_.size() >= 2) {
      const auto &a = rtf_window_.front(), &b = rtf_window_.back();
      stats_.rtf = b.first > a.first ? (b.second - a.second) / (b.first - a.first) : 0;
    }
    stats_.behind = now < behind_until_;
    if (now - rcond_time_ > 0.25 || now < rcond_time_) {  // what inspect prints, at the current state
      const ConditionReport r = sim_->conditioning();
      stats_.rcond_mech = running_.solver.method == Method::Ictm ? r.rcond_G_ua : r.rcond_A;
      stats_.rcond_chain = r.rcond_chain.empty() ? 0 : *std::min_element(r.rcond_chain.begin(), r.rcond_chain.end());
      rcond_time_ = now;
    }
    stats_.fallbacks = sim_->fallbacks();
    stats_.switches = sim_->partition_switches();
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
    if (show_panel) draw_panel(*this);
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
  if (csv_) {
    csv_->write(snap_);  // the last state
    csv_->close();
  }
  if (g_interrupted)
    std::fprintf(stderr, "loopsim view: interrupted at t = %.6f s%s\n", snap_.t,
                 csv_ ? ("; " + opt_.csv + " holds the rows until then").c_str() : "");
  if (g_interrupted) return 130;
  // a scripted session is a batch run: an output it asked for and did not get is a failure
  if (script_ && write_failed_) {
    std::fprintf(stderr, "loopsim view: an output of the script could not be written (above)\n");
    return 1;
  }
  return 0;
}

}  // namespace loopsim::view
