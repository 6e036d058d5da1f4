// The flags of `loopsim view` (app/view/main.cpp), read without a window:
// errors name the flag (InputError, exit 2).
#pragma once

#include <string>

#include "app/cli.hpp"
#include "sim/model/error.hpp"

namespace loopsim::view {

struct ViewOptions {
  std::string scene_file;
  cli::SolverFlags solver;
  cli::OdeCliFlags ode;
  int width = 1280, height = 720;
  bool camera_given = false;
  CameraSettings camera;
  bool paused = false;
  double speed = 1.0;
  bool msaa4 = false;        // --aa msaa4 (default none: see README "Interactive viewer")
  double fps_cap = 60.0;     // frames per second at most; 0: as fast as it draws
  std::string script;        // --script FILE.json
  std::string out_dir = "."; // screenshots, saved scenes, recordings
  std::string csv;           // --csv FILE: one trajectory row per step (the simulate format)
  bool panel = true;
};

// Every flag of the command line and its one SCENE.
inline ViewOptions read_view_options(cli::Args& args) {
  ViewOptions o;
  std::string v;
  if (args.value("--size", v)) cli::parse_size(v, o.width, o.height);
  if (args.value("--camera", v)) {
    cli::parse_camera(v, o.camera);
    o.camera_given = true;
  }
  o.paused = args.flag("--paused");
  if (args.value("--speed", v)) {
    o.speed = cli::parse_double("--speed", v);
    if (!(o.speed >= 1.0 / 16 && o.speed <= 16)) throw InputError("--speed: must lie in 1/16 .. 16, got '" + v + "'");
  }
  if (args.value("--aa", v)) {
    if (v != "none" && v != "msaa4") throw InputError("--aa: expected none or msaa4 in the window, got '" + v + "'");
    o.msaa4 = v == "msaa4";
  }
  if (args.value("--fps-cap", v)) {
    o.fps_cap = cli::parse_double("--fps-cap", v);
    // a frame waits at most a second: a signal is seen within it
    if (!(o.fps_cap == 0 || (o.fps_cap >= 1 && o.fps_cap <= 1000)))
      throw InputError("--fps-cap: must be 0 (no cap) or lie in 1..1000, got '" + v + "'");
  }
  args.value("--out", o.out_dir);
  args.value("--csv", o.csv);
  args.value("--script", o.script);
  o.panel = !args.flag("--no-panel");
  o.solver = cli::read_solver_flags(args);
  o.ode = cli::read_ode_flags(args);
  const std::vector<std::string> pos = args.positional();
  if (pos.size() != 1) throw InputError("view: expected one SCENE file (see loopsim view --help)");
  o.scene_file = pos[0];
  return o;
}

}  // namespace loopsim::view
