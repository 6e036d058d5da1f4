// libFuzzer target for the input readers: the scene and mechanism loaders,
// the torque-history reader, the flag parser, the viewer's script reader and
// the command lines. The first byte picks the reader (0 scene, of either format, 1 mechanism,
// 2 torque history, 3 simulate's flags, 4 viewer script, 5 a command line:
// its first line the command, 6 a mechanism in the graph format), the rest is the input (written to a file: the
// loaders read files; flags and command lines are one argument a line).
// InputError is the expected way to refuse; anything else (a crash, another
// exception, a sanitizer report, a hang past -timeout) is a finding.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/view/view_options.hpp"
#include "app/view/view_script.hpp"
#include "sim/model/actuator.hpp"
#include "sim/model/error.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/mechanism_io.hpp"
#include "sim/model/scene.hpp"
#include "sim/io/scene_file.hpp"
#include "sim/io/torque_csv.hpp"

namespace fs = std::filesystem;
using namespace loopsim;

namespace {

fs::path g_dir;     // scratch: mechanisms/ (copies of the assets), scenes/
Scene g_scene;      // a loaded reference scene, for the flags

void write(const fs::path& p, const uint8_t* data, size_t size) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// One argument a line, after `loopsim COMMAND`.
std::vector<std::string> words(const uint8_t* data, size_t size, const std::string& command) {
  std::vector<std::string> out{"loopsim", command};
  std::string w;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') out.push_back(std::move(w)), w.clear();
    else w.push_back(static_cast<char>(data[i]));
  }
  if (!w.empty()) out.push_back(w);
  return out;
}

// The solver and ODE flags over the reference scene, as every command applies them.
void apply_to_scene(const cli::SolverFlags& sf, const cli::OdeCliFlags& of) {
  Scene s = g_scene;
  cli::apply_solver_flags(sf, s);
  cli::apply_ode_flags(of, s);
}

// The flags of simulate, render, bench and inspect, read as those commands
// read them (app/cmd_*.cpp: their parsing is not separate from running).
void command_flags(cli::Args& a, const std::string& command) {
  std::string v;
  int width = 0, height = 0;
  CameraSettings camera;
  a.value("--out", v);
  if (command == "bench") {
    a.value("--scenarios", v);
    a.value("--assets", v);
    a.flag("--quick");
    if (a.value("--jobs", v)) cli::parse_long("--jobs", v);
    a.flag("--op-counts");
    a.flag("--graph");
    a.flag("--scaling");
    for (const char* count : {"--evals", "--steps", "--repeats"})
      if (a.value(count, v)) cli::parse_long(count, v);
    a.positional();
    return;
  }
  if (command == "render") {
    if (a.value("--size", v)) cli::parse_size(v, width, height);
    if (a.value("--fps", v)) cli::parse_double("--fps", v);
    if (a.value("--camera", v)) cli::parse_camera(v, camera);
    a.value("--aa", v);
    a.value("--video", v);
    a.flag("--no-png");
    a.value("--png", v);
    a.flag("--no-overlay");
    if (a.value("--threads", v)) cli::parse_long("--threads", v);
  }
  if (command == "simulate" && a.value("--every", v)) cli::parse_long("--every", v);
  if (command == "simulate") a.value("--path", v);
  const cli::SolverFlags sf = command == "inspect" ? cli::SolverFlags{} : cli::read_solver_flags(a);
  const cli::OdeCliFlags of = command == "inspect" ? cli::OdeCliFlags{} : cli::read_ode_flags(a);
  a.positional();
  apply_to_scene(sf, of);
  if (command == "render") {
    CameraSettings c = g_scene.render.camera;
    cli::apply_camera_flag(camera, c);
  }
}

// A command line: the first line names the command, the rest are its arguments.
void command_line(const uint8_t* data, size_t size) {
  const uint8_t* end = std::find(data, data + size, uint8_t('\n'));
  const std::string command(data, end);
  const size_t skip = end - data + (end < data + size);
  std::vector<std::string> w = words(data + skip, size - skip, command);
  std::vector<char*> argv;
  for (std::string& s : w) argv.push_back(s.data());
  try {
    cli::Args a(static_cast<int>(argv.size()), argv.data(), 2);
    if (a.help()) return;
    if (command == "view") {
      const view::ViewOptions o = view::read_view_options(a);
      apply_to_scene(o.solver, o.ode);
    } else {
      command_flags(a, command);
    }
  } catch (const InputError& e) {
    (void)cli::one_line(e.what());  // every message is printed through it
    throw;
  }
}

void flags(const uint8_t* data, size_t size) {
  std::vector<std::string> w = words(data, size, "simulate");
  std::vector<char*> argv;
  for (std::string& s : w) argv.push_back(s.data());
  cli::Args a(static_cast<int>(argv.size()), argv.data(), 2);
  std::string v;
  int width = 0, height = 0;
  CameraSettings camera;
  if (a.value("--size", v)) cli::parse_size(v, width, height);
  if (a.value("--camera", v)) cli::parse_camera(v, camera);
  if (a.value("--every", v)) cli::parse_long("--every", v);
  if (a.value("--fps", v)) cli::parse_double("--fps", v);
  const cli::SolverFlags sf = cli::read_solver_flags(a);
  const cli::OdeCliFlags of = cli::read_ode_flags(a);
  a.positional();
  apply_to_scene(sf, of);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("loopsim_fuzz_" + std::to_string(getpid()));
  fs::remove_all(g_dir);
  fs::create_directories(g_dir / "scenes");
  fs::copy(std::string(LOOPSIM_ASSETS) + "/mechanisms", g_dir / "mechanisms");
  fs::copy(std::string(LOOPSIM_FUZZ_SEEDS) + "/torques.csv", g_dir / "scenes" / "torques.csv");
  g_scene = load_scene(std::string(LOOPSIM_ASSETS) + "/scenes/shoulder-track.json");
  std::atexit([] { fs::remove_all(g_dir); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 7;
  ++data, --size;
  try {
    if (which == 0) {
      const fs::path p = g_dir / "scenes" / "fuzz.json";
      write(p, data, size);
      if (is_graph_scene(p.string())) load_graph_scene(p.string());
      else load_scene(p.string());
    } else if (which == 1) {
      const fs::path p = g_dir / "mechanisms" / "fuzz.json";
      write(p, data, size);
      load_mechanism(p.string());
    } else if (which == 2) {
      const fs::path p = g_dir / "scenes" / "fuzz.csv";
      write(p, data, size);
      ActuatorLaw law;
      load_torque_csv(law, p.string(), 3);
    } else if (which == 3) {
      flags(data, size);
    } else if (which == 4) {
      const fs::path p = g_dir / "scenes" / "script.json";
      write(p, data, size);
      // a spatial scene without a torque history, and a planar one with
      view::Script script(p.string(), size % 2 ? view::ScriptScene{6, false} : view::ScriptScene{3, true});
      for (int n = 0; n < 100000; ++n) {  // the timeline's first events, as the viewer plays them
        const view::ScriptEvent* e = script.next_due(view::kMaxScriptTime + view::kMaxDragSeconds);
        if (!e) break;
        (void)script.action(*e);
      }
    } else if (which == 5) {
      command_line(data, size);
    } else {
      const fs::path p = g_dir / "mechanisms" / "graph.json";
      write(p, data, size);
      load_graph_mechanism(p.string());
    }
  } catch (const InputError&) {
  }
  return 0;
}
