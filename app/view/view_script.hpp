// `loopsim view SCENE --script FILE.json`: timed UI actions replayed through
// the same handlers as the keyboard, the mouse and the panel.
//
//   {
//     "clock": "frames",   // "wall" (default): action times are wall seconds;
//                          // "frames": the view clock advances exactly 1/fps
//                          // per frame, so a run is the same on any machine
//     "fps": 60,           // frames per second of the "frames" clock, 1..1000
//     "actions": [
//       {"at": 0.0, "set": "kp", "value": 250},          // a panel field (below)
//       {"at": 0.5, "key": "space"},                      // space right backspace [ ] r f tab p v
//       {"at": 1.0, "drag": {"from": [640, 300], "to": [700, 260],
//                            "ctrl": true, "button": "left", "duration": 0.5}},
//       {"at": 1.0, "drag": {"from_world": [0, 0, 1.0], "by": [120, 0], "ctrl": true}},
//       {"at": 1.0, "mouse": "press", "x": 640, "y": 300, "button": "left", "ctrl": true},
//       {"at": 1.0, "scroll": -2},
//       {"at": 2.0, "restart": true},
//       {"at": 2.0, "resize": [960, 540]},       // the window's size in pixels
//       {"at": 2.0, "screenshot": "shot.png"},  // relative paths: under --out
//       {"at": 2.0, "save": "tuned.json"},
//       {"at": 2.0, "dump": "state.json"},     // time, steps, energy, E0, work, platform position
//       {"at": 2.0, "record": "rec"},          // starts or stops recording into that directory
//       {"at": 3.0, "quit": true}
//     ]
//   }
//
// "at" is seconds on the view clock since the window opened, non-decreasing.
// Fields of "set": law (pd, constant, none, csv), kp, kd, frequency,
// offset[i], amplitude[i], phase[i] (rad), effort[i] (N or N m), method,
// integrator, dt, projection (bool), independent (adaptive, actuated),
// gravity[i] (m/s^2), ode (bool), ode.stepper (world, quick), ode.erp,
// ode.cfm, ode.dt, speed, plot_window, follow (bool), panel (bool),
// camera.azimuth, camera.elevation, camera.distance. The whole file, every
// value in its range (the constants below), is checked before the window
// opens: errors name the file, the action's index and the field (exit 2).
//
// Parsing needs no window: this header and view_script.cpp include no GLFW,
// ImGui or GL (the fuzz target reads scripts through them); the Viewer plays
// the events (view_input.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace loopsim::view {

// The ranges of a script's numbers (README "Scripts").
constexpr double kMinScriptFps = 1, kMaxScriptFps = 1000;  // frames per second
constexpr double kMaxScriptTime = 1e6;     // s: "at"
constexpr double kMaxDragSeconds = 60;     // s: a drag's "duration"
constexpr double kMaxPixels = 1e5;         // |x|, |y| of mouse and drag positions and offsets
constexpr double kMaxScroll = 100;         // wheel steps of one "scroll"
constexpr std::size_t kMaxActions = 100000;
constexpr std::size_t kMaxEvents = 1000000;  // the actions with each drag's press, moves and release
constexpr std::size_t kMaxPathBytes = 4096;  // file names

// What a script's values are checked against: the scene's.
struct ScriptScene {
  int dof = 0;           // offset[i], amplitude[i], phase[i], effort[i]: i < dof
  bool has_csv = false;  // "law": "csv" only when the scene has a torque history
};

// A "set" value, checked: the field's name and index, and the value as a number, flag or word.
struct FieldValue {
  std::string base;  // "kp", "offset", "camera.distance", ...
  int index = -1;    // offset[i] etc.; -1 for plain names
  double number = 0;
  bool flag = false;
  std::string word;
};
// Checks `value` for the field `name` (errors: InputError, `where` + ": ..." ).
FieldValue check_field(const std::string& name, const nlohmann::json& value, const ScriptScene& scene,
                       const std::string& where);

struct ScriptAction {
  double at = 0;
  std::string what;     // "set", "key", "mouse", "drag", "scroll", "restart", "resize", "screenshot", "save", "dump", "record", "quit"
  std::string name;     // key: key name; mouse: press/move/release; file actions: path
  FieldValue field;     // set
  double x = 0, y = 0;  // mouse, drag start: window pixels from the top left (plus `world`'s); scroll: y; resize: W, H
  bool world = false;   // x, y are an offset from where the world point `w` shows
  double w[3] = {0, 0, 0};
  double to_x = 0, to_y = 0;  // drag: the end (pixels, or the offset `by`)
  double duration = 0;        // drag: seconds from the press to the release
  int moves = 0;              // drag: moves from the press to the release
  int button = 0;             // 0 left, 1 right, 2 middle
  bool ctrl = false;
};

// One event of the timeline: an action, or a step of a drag (0 the press,
// 1..moves the moves, moves + 1 the release).
struct ScriptEvent {
  double at;
  std::uint32_t action, step;
};

class Script {
 public:
  // Reads and checks the whole file (InputError naming file, action and field).
  Script(const std::string& path, const ScriptScene& scene);
  bool frame_clock() const { return frame_clock_; }
  double fps() const { return fps_; }
  // The next event due at view-clock time `now` (nullptr when none), in time order.
  const ScriptEvent* next_due(double now);
  // What the event does: its action, or for a drag's step the mouse press, move or release.
  ScriptAction action(const ScriptEvent& e) const;
  bool done() const { return next_ >= events_.size(); }
  const std::vector<ScriptEvent>& events() const { return events_; }

 private:
  std::vector<ScriptAction> actions_;
  std::vector<ScriptEvent> events_;
  size_t next_ = 0;
  bool frame_clock_ = false;
  double fps_ = 60;
};

// The key names of "key" (space right backspace [ ] tab a..z).
bool known_key(const std::string& name);

}  // namespace loopsim::view
