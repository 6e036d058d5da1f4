// loopsim view: the interactive window. One Viewer holds the running
// simulation (and the optional ODE world), what the tuning panel edits, the
// camera and the input state; each frame it advances the simulation to the
// wall clock, draws through FrameDraw (the drawing of `loopsim render`) and
// the panel (view_panel.cpp), and plays the script's actions (view_script.hpp).
//
// Time: simulated time runs at `speed` x the view clock (wall time, or with a
// script's "clock": "frames" exactly 1/fps per frame, for reproducible runs),
// decoupled from the frame rate. A frame steps at most a budget of wall time
// (40 ms); when the steps it needs take longer, the clock is re-anchored and
// the status says the machine cannot keep up.
#pragma once

#include <chrono>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/trajectory_csv.hpp"
#include "app/view/view_options.hpp"
#include "app/view/view_script.hpp"
#include "render/backends/context_glfw.hpp"
#include "render/output/frame.hpp"
#include "render/gl/frame_draw.hpp"
#include "render/output/frame_writer.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/video.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/step/simulation.hpp"

struct ImGuiContext;

namespace loopsim::view {

// Live numbers of the last frame, for the panel.
struct LiveStats {
  double ns_per_step = 0, rtf = 0, fps = 0;
  bool behind = false;      // the machine could not keep up in the last second
  double rcond_chain = 0, rcond_mech = 0;
  long fallbacks = 0, switches = 0;
};

class Viewer {
 public:
  explicit Viewer(const ViewOptions& options);
  ~Viewer();
  int run();  // the exit code

  // --- what the panel and the script change (view_panel.cpp, view_script.cpp)
  Scene tuned;                 // the settings the next start uses; the law also applies live
  bool ode_on = false;         // the ODE world beside the minimal model (takes a restart)
  bool paused = false, follow = false, show_panel = true;
  double speed = 1.0;
  double plot_window = 5.0;

  void law_changed();          // applies tuned.actuator from the next control instant
  bool restart_pending() const;  // a tuned setting differs from the running one
  std::string restart_reason() const;
  void restart();              // a new run from the scene's start with the tuned settings
  void step_one_period();      // while paused: one control period
  void set_speed(double s);
  void reset_camera();
  render::Camera& camera();
  void save_scene(const std::string& path);
  void screenshot(const std::string& path);  // after the next frame is drawn
  void toggle_record(const std::string& dir);
  void quit() { quit_ = true; }
  void resize(int width, int height);  // the window (the script's "resize")
  void write_state(const std::string& path);  // the script's "dump": time, energy, work, platform
  ScriptScene script_scene() const;  // what "set" values are checked against

  // --- what the panel shows
  const Simulation& sim() const { return *sim_; }
  const Snapshot& snapshot() const { return snap_; }
  const LiveStats& stats() const { return stats_; }
  bool stopped() const { return !stop_message_.empty(); }
  const std::string& stop_message() const { return stop_message_; }
  double e0() const { return e0_; }
  bool recording() const { return writer_ != nullptr; }
  const std::string& last_message() const { return message_; }
  std::string renderer() const { return window_->renderer(); }

  // --- input, from GLFW callbacks and from the script (the same path)
  void key(int key, int mods);
  void mouse_button(int button, bool press, int mods);
  void cursor(double x, double y);
  void scroll(double dy);
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;  // window pixels of a world point

 private:
  void start();  // builds the simulation, ODE world, history, drawing from `tuned`
  render::Camera default_camera(const render::MechanismView& probe, int fb_width, int fb_height) const;
  void advance(double now);
  void step_once();
  void on_stop(const std::string& message);
  void update_perturbation();
  void draw_frame();
  void after_draw();
  Eigen::Vector3d ray_dir(double x, double y) const;
  double view_clock();
  void re_anchor();

  ViewOptions opt_;
  ImGuiContext* ui_ = nullptr;  // the panel's ImGui context (the overlay has its own)
  bool sim_started_ = false, draw_started_ = false, paused_by_stop_ = false;
  std::unique_ptr<render::GlfwWindow> window_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<OdeComparison> ode_;
  Scene running_;              // the settings of the running simulation
  bool running_ode_ = false;
  std::unique_ptr<render::FrameDraw> draw_;
  std::unique_ptr<render::PlotHistory> history_;
  std::unique_ptr<TrajectoryCsv> csv_;
  RenderSettings render_settings_;
  Snapshot snap_, ode_snap_;
  std::vector<render::DrawItem> items_;
  render::OverlayFrame overlay_;
  double e0_ = 0;
  std::string stop_message_, message_;
  LiveStats stats_;

  // pacing
  std::chrono::steady_clock::time_point wall0_;
  long frame_ = 0;
  double clock_anchor_ = 0, sim_anchor_ = 0;
  double step_seconds_ = 0;
  long step_count_ = 0;
  std::deque<std::pair<double, double>> rtf_window_;  // (clock, sim time) over the last second
  double behind_until_ = -1, rcond_time_ = -1;
  bool quit_ = false;

  // camera and input
  render::Camera home_camera_;
  double mouse_x_ = 0, mouse_y_ = 0;
  int drag_button_ = -1;
  bool perturbing_ = false;
  Eigen::Vector3d anchor_body_ = Eigen::Vector3d::Zero();  // the grabbed point, platform frame
  Eigen::Vector3d grab_target_ = Eigen::Vector3d::Zero();  // where the spring pulls it, world
  double grab_depth_ = 0;    // distance of the grab plane along the view direction
  double spring_k_ = 0;      // N/m

  // output
  std::vector<std::string> pending_shots_, pending_dumps_;
  void dump_state(const std::string& path);
  std::unique_ptr<render::VideoPipe> video_;
  std::unique_ptr<render::FrameWriter> writer_;
  render::FramePool pool_;
  long record_frames_ = 0;
  int record_w_ = 0, record_h_ = 0;
  std::string record_dir_;
  int shot_count_ = 0, save_count_ = 0, record_count_ = 0;
  bool write_failed_ = false;  // a save, screenshot, recording or dump failed (a script then exits 1)

  std::unique_ptr<Script> script_;
  void play_script(double now);  // every event due at view-clock time `now` (view_input.cpp)
  void play(const ScriptAction& a);
};

// A panel field by name (the panel's edits): checked as a script's "set"
// (check_field), then applied; throws InputError naming `where` and the field.
void set_field(Viewer& v, const std::string& name, const nlohmann::json& value, const std::string& where);
void apply_field(Viewer& v, const FieldValue& f);
// GLFW key code of a script key name (known_key), -1 if unknown.
int key_code(const std::string& name);

}  // namespace loopsim::view
