// What every loopsim view window has, whatever it simulates: the GLFW window
// and its ImGui context, the view clock and the pacing of the steps, the frame
// loop, the camera and its mouse controls, the script's timeline, and the
// outputs (screenshots, recordings, the script's dumps). Viewer (a chain
// scene, viewer.hpp) and GraphViewer (a graph scene, graph_viewer.hpp) fill
// in the simulation, its drawing, its panel and its dump.
//
// Time: simulated time runs at `speed` x the view clock (wall time, or with a
// script's "clock": "frames" exactly 1/fps per frame, for reproducible runs),
// decoupled from the frame rate. A frame steps at most a budget of wall time
// (40 ms); when the steps it needs take longer, the clock is re-anchored and
// the status says the machine cannot keep up.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "app/view/view_options.hpp"
#include "app/view/view_script.hpp"
#include "render/backends/context_glfw.hpp"
#include "render/gl/frame_draw.hpp"
#include "render/output/frame.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/video.hpp"

struct ImGuiContext;

namespace loopsim::view {

// Live numbers of the last frame, for the panel.
struct LiveStats {
  double ns_per_step = 0, rtf = 0, fps = 0;
  bool behind = false;      // the machine could not keep up in the last second
  double rcond_chain = 0, rcond_mech = 0;
  long fallbacks = 0, switches = 0;
};

class ViewerBase {
 public:
  explicit ViewerBase(const ViewOptions& options);
  virtual ~ViewerBase();
  ViewerBase(const ViewerBase&) = delete;
  ViewerBase& operator=(const ViewerBase&) = delete;
  int run();  // the exit code

  // --- what the panel and the script change
  bool paused = false, follow = false, show_panel = true;
  double speed = 1.0;
  virtual void restart() = 0;          // a new run from the scene's start
  virtual void step_one_period() = 0;  // while paused: one control period (a step where the law has none)
  bool stopped() const { return !stop_message_.empty(); }  // the simulation stopped (the window stays open)
  const std::string& stop_message() const { return stop_message_; }
  virtual void save_scene(const std::string& path) = 0;
  void set_speed(double s);
  void reset_camera();
  render::Camera& camera() { return draw_->camera(); }
  void screenshot(const std::string& path);  // after the next frame is drawn
  void toggle_record(const std::string& dir);
  void quit() { quit_ = true; }
  void resize(int width, int height);  // the window (the script's "resize")
  void write_state(const std::string& path);  // the script's "dump", after the next frame

  // --- what the panel shows
  const LiveStats& stats() const { return stats_; }
  bool recording() const { return writer_ != nullptr; }
  const std::string& last_message() const { return message_; }
  std::string renderer() const { return window_->renderer(); }

  // --- input, from GLFW callbacks and from the script (the same path)
  virtual void key(int key, int mods);  // the keys of every window (main.cpp's help)
  virtual void mouse_button(int button, bool press, int mods);
  virtual void cursor(double x, double y);  // orbit (left drag), pan (right or middle drag)
  void scroll(double dy);
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;  // window pixels of a world point

 protected:
  // The window, its callbacks and the panel's ImGui context.
  void open_window(const std::string& title);
  // `probe`'s camera from `cs` framing `box` in what the overlay (`rs`) and
  // the panel leave free of a fw x fh frame.
  render::Camera frame_beside_panel(const render::MechanismLayout& probe, const CameraSettings& cs,
                                    const RenderSettings& rs, const Eigen::AlignedBox3d& box, int fw, int fh) const;
  double view_clock();
  void re_anchor();
  Eigen::Vector3d ray_dir(double x, double y) const;
  void play_script(double now);  // every event due at view-clock time `now`
  virtual void play(const ScriptAction& a);
  // the status line's tail: the speed, "cannot keep up", "paused", "STOPPED"
  std::string status_tail() const;
  // the time and the step of the running simulation
  virtual double sim_time() const = 0;
  virtual double step_dt() const = 0;
  // one step (its time into step_seconds_, step_count_); a failure calls on_stop
  virtual void step_once() = 0;
  void on_stop(const std::string& message);  // pauses, says why on stderr
  // A dump's JSON object `text` (open, its last field written) closed with
  // "bodies_px", the window box the points project to, and written to path;
  // a failure is said on stderr and fails a script.
  void write_dump(std::string text, const std::vector<Eigen::Vector3d>& points, const std::string& path);
  void clear_stop();  // a new start: a stop's pause ends
  // per frame: before the steps (the ctrl-drag's spring), the numbers after them
  virtual void before_steps() {}
  virtual void frame_stats(double now) { (void)now; }
  virtual void draw_panel() = 0;
  virtual void draw_frame() = 0;  // the scene into the window (draw_)
  virtual void apply_set(const FieldValue& f) = 0;  // a script's "set"
  virtual void dump_state(const std::string& path) = 0;
  virtual const std::string& scene_name() const = 0;  // default file names
  // after the loop: closes what the run wrote; a note for the interrupt line
  virtual std::string finish_run() { return ""; }
  ViewOptions opt_;
  ImGuiContext* ui_ = nullptr;  // the panel's ImGui context (the overlay has its own)
  std::unique_ptr<render::GlfwWindow> window_;
  std::unique_ptr<render::FrameDraw> draw_;
  render::Camera home_camera_;
  std::unique_ptr<Script> script_;
  std::string stop_message_, message_;
  LiveStats stats_;
  bool write_failed_ = false;  // a save, screenshot, recording or dump failed (a script then exits 1)

  // pacing
  double step_seconds_ = 0;
  long step_count_ = 0;
  long frame_ = 0;

  // input
  double mouse_x_ = 0, mouse_y_ = 0;
  int drag_button_ = -1;

 private:
  void advance(double now);
  void after_draw();
  std::chrono::steady_clock::time_point wall0_;
  double clock_anchor_ = 0, sim_anchor_ = 0;
  std::deque<std::pair<double, double>> rtf_window_;  // (clock, sim time) over the last second
  double behind_until_ = -1;
  bool quit_ = false, paused_by_stop_ = false;

  std::vector<std::string> pending_shots_, pending_dumps_;
  std::unique_ptr<render::VideoPipe> video_;
  std::unique_ptr<render::FrameWriter> writer_;
  render::FramePool pool_;
  long record_frames_ = 0;
  int record_w_ = 0, record_h_ = 0;
  std::string record_dir_;
  int shot_count_ = 0, record_count_ = 0;
};

// GLFW key code of a script key name (known_key), -1 if unknown.
int key_code(const std::string& name);
// A file name of the script or the panel: relative ones under `dir`.
std::string under(const std::string& dir, const std::string& name);

}  // namespace loopsim::view
