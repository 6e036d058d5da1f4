// `loopsim view SCENE --script FILE.json`: timed UI actions replayed through
// the same handlers as the keyboard, the mouse and the panel.
//
//   {
//     "clock": "frames",   // "wall" (default): action times are wall seconds;
//                          // "frames": the view clock advances exactly 1/fps
//                          // per frame, so a run is the same on any machine
//     "fps": 60,           // frames per second of the "frames" clock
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
// camera.azimuth, camera.elevation, camera.distance. Errors name the file and
// the action (exit 2) before the window opens.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace loopsim::view {

class Viewer;

struct ScriptAction {
  double at = 0;
  std::string what;     // "set", "key", "mouse", "scroll", "restart", "screenshot", "save", "dump", "record", "quit"
  std::string name;     // set: field; key: key name; mouse: press/move/release; file actions: path
  nlohmann::json value; // set: the value
  double x = 0, y = 0;  // mouse position, window pixels from the top left (plus `world`'s); scroll: y
  bool world = false;   // x, y are an offset from where the world point `w` shows
  double w[3] = {0, 0, 0};
  int button = 0;       // 0 left, 1 right, 2 middle
  bool ctrl = false;
  std::string where;    // "FILE: actions[3]" for errors while playing
};

class Script {
 public:
  // Reads and checks the whole file (InputError naming file and action).
  explicit Script(const std::string& path);
  bool frame_clock() const { return frame_clock_; }
  double fps() const { return fps_; }
  // Plays every action due at view-clock time `now`.
  void play(Viewer& v, double now);
  bool done() const { return next_ >= actions_.size(); }

 private:
  void apply(Viewer& v, const ScriptAction& a);
  std::vector<ScriptAction> actions_;
  size_t next_ = 0;
  bool frame_clock_ = false;
  double fps_ = 60;
};

// A panel field by name (the "set" action); throws InputError naming `where`.
void set_field(Viewer& v, const std::string& name, const nlohmann::json& value, const std::string& where);
// GLFW key code of a script key name, -1 if unknown.
int key_code(const std::string& name);

}  // namespace loopsim::view
