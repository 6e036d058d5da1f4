// loopsim view on a chain scene (Scene, Simulation): the running simulation
// (and the optional ODE world), what the tuning panel edits and the ctrl-drag
// spring on the platform; each frame (viewer_base.hpp: the clock, the loop)
// it draws through FrameDraw (the drawing of `loopsim render`) and the panel
// (view_panel.cpp), and plays the script's actions (view_script.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/trajectory_csv.hpp"
#include "app/view/viewer_base.hpp"
#include "render/gl/plot_history.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::view {

class Viewer : public ViewerBase {
 public:
  explicit Viewer(const ViewOptions& options);
  ~Viewer() override;

  // --- what the panel and the script change (view_panel.cpp, view_script.cpp)
  Scene tuned;                 // the settings the next start uses; the law also applies live
  bool ode_on = false;         // the ODE world beside the minimal model (takes a restart)
  double plot_window = 5.0;

  void law_changed();          // applies tuned.actuator from the next control instant
  bool restart_pending() const;  // a tuned setting differs from the running one
  std::string restart_reason() const;
  void restart() override;     // a new run from the scene's start with the tuned settings
  void step_one_period() override;
  void save_scene(const std::string& path) override;
  ScriptScene script_scene() const;  // what "set" values are checked against

  // --- what the panel shows
  const Simulation& sim() const { return *sim_; }
  const Snapshot& snapshot() const { return snap_; }
  double e0() const { return e0_; }

  // --- input: f (follow), ctrl+s (save) and the ctrl-drag spring besides the common ones
  void key(int key, int mods) override;
  void mouse_button(int button, bool press, int mods) override;
  void cursor(double x, double y) override;

 private:
  void start();  // builds the simulation, ODE world, history, drawing from `tuned`
  render::Camera default_camera(const render::MechanismView& probe, int fb_width, int fb_height) const;
  double sim_time() const override { return sim_->time(); }
  double step_dt() const override { return running_.solver.dt; }
  void step_once() override;
  void before_steps() override;  // the spring of a ctrl-drag
  void frame_stats(double now) override;
  void draw_panel() override;
  void draw_frame() override;
  void apply_set(const FieldValue& f) override;
  void dump_state(const std::string& path) override;  // time, energy, work, platform
  const std::string& scene_name() const override { return running_.name; }
  std::string finish_run() override;

  bool sim_started_ = false, draw_started_ = false;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<OdeComparison> ode_;
  Scene running_;              // the settings of the running simulation
  bool running_ode_ = false;
  std::unique_ptr<render::PlotHistory> history_;
  std::unique_ptr<TrajectoryCsv> csv_;
  RenderSettings render_settings_;
  Snapshot snap_, ode_snap_;
  std::vector<render::DrawItem> items_;
  render::OverlayFrame overlay_;
  double e0_ = 0;
  double rcond_time_ = -1;
  int save_count_ = 0;

  // the ctrl-drag spring
  bool perturbing_ = false;
  Eigen::Vector3d anchor_body_ = Eigen::Vector3d::Zero();  // the grabbed point, platform frame
  Eigen::Vector3d grab_target_ = Eigen::Vector3d::Zero();  // where the spring pulls it, world
  double grab_depth_ = 0;    // distance of the grab plane along the view direction
  double spring_k_ = 0;      // N/m
};

// A panel field by name (the panel's edits): checked as a script's "set"
// (check_field), then applied; throws InputError naming `where` and the field.
void set_field(Viewer& v, const std::string& name, const nlohmann::json& value, const std::string& where);
void apply_field(Viewer& v, const FieldValue& f);

}  // namespace loopsim::view
