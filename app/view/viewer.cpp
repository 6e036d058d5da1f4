#include "app/view/viewer.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/interrupt.hpp"
#include "app/view/view_panel.hpp"
#include "render/gl/camera.hpp"
#include "render/gl/motion_bounds.hpp"
#include "sim/model/error.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim::view {

Viewer::Viewer(const ViewOptions& o) : ViewerBase(o) {
  tuned = load_scene(o.scene_file);
  cli::apply_solver_flags(o.solver, tuned);
  cli::apply_ode_flags(o.ode, tuned);
  if (o.camera_given) cli::apply_camera_flag(o.camera, tuned.render.camera);
  ode_on = o.ode.compare;
  // the scene, the first state and the whole script before the window: bad
  // input is exit 2 without a flash of a window
  sim_ = make_simulation(tuned, cli::simd_from_environment());
  if (!o.script.empty()) script_ = std::make_unique<Script>(o.script, script_scene());
  open_window("loopsim view - " + tuned.name);
  start();
  home_camera_ = draw_->camera();
}

Viewer::~Viewer() = default;

// The camera that frames the box of the motion (its first seconds: at most
// 1 s of wall time ahead) in the part of the window the overlay and the panel
// leave free, as `loopsim render` frames its frames, from the scene's
// direction (frame_beside_panel). A scene's target and distance place the
// mechanism in render's frame, which has no panel, so they count here only
// when --camera gives them.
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
  return frame_beside_panel(probe, cs, render_settings_, box, fw, fh);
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
  clear_stop();
  message_.clear();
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
  overlay_.status = render::status_text(snap_.t, running_.solver, stats_.ns_per_step) + status_tail();
  draw_->draw(items_, &overlay_, 0);
}

void Viewer::draw_panel() { view::draw_panel(*this); }

void Viewer::frame_stats(double now) {
  if (now - rcond_time_ > 0.25 || now < rcond_time_) {  // what inspect prints, at the current state
    const ConditionReport r = sim_->conditioning();
    stats_.rcond_mech = running_.solver.method == Method::Ictm ? r.rcond_G_ua : r.rcond_A;
    stats_.rcond_chain = r.rcond_chain.empty() ? 0 : *std::min_element(r.rcond_chain.begin(), r.rcond_chain.end());
    rcond_time_ = now;
  }
  stats_.fallbacks = sim_->fallbacks();
  stats_.switches = sim_->partition_switches();
}

std::string Viewer::finish_run() {
  if (!csv_) return "";
  csv_->write(snap_);  // the last state
  csv_->close();
  return "; " + opt_.csv + " holds the rows until then";
}

}  // namespace loopsim::view
