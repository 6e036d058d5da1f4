// Command-line parsing shared by the loopsim commands.
#pragma once

#include <string>
#include <vector>

#include "sim/io/graph_scene.hpp"
#include "sim/model/scene.hpp"
#include "sim/pack/chain_pack.hpp"

namespace loopsim::cli {

// Arguments after the command name, consumed flag by flag.
class Args {
 public:
  Args(int argc, char** argv, int first);
  bool flag(const std::string& name);                     // --name
  bool value(const std::string& name, std::string& out);  // --name VALUE or --name=VALUE
  std::vector<std::string> positional();                  // the rest; unknown flags are errors
  bool help() const { return help_; }

 private:
  std::vector<std::string> args_;
  std::vector<bool> used_;
  bool help_ = false;
};

// Flag values; errors name the flag.
double parse_double(const std::string& flag, const std::string& v);  // finite, not subnormal
long parse_long(const std::string& flag, const std::string& v);      // fits an int
bool parse_on_off(const std::string& flag, const std::string& v);
void parse_size(const std::string& v, int& w, int& h);               // --size WxH, 16..8192 each
void parse_camera(const std::string& v, CameraSettings& c);          // --camera AZ,EL,DIST[,TX,TY,TZ]
// The flag's angles and distance (and its target, when given) over the scene's camera.
void apply_camera_flag(const CameraSettings& flag, CameraSettings& c);

// --method, --integrator, --dt, --duration, --projection: read before the
// scene is loaded, applied after, so that flags override the scene.
struct SolverFlags {
  std::string method, integrator, dt, duration, projection, independent, tol, on_defect;
};
SolverFlags read_solver_flags(Args& a);
void apply_solver_flags(const SolverFlags& f, Scene& s);

// --compare-ode and the --ode-* flags (sim/model/ode_settings.hpp), shared by
// simulate and render: read before the scene is loaded, applied after.
struct OdeCliFlags {
  bool compare = false;
  OdeFlags values;
};
OdeCliFlags read_ode_flags(Args& a);
// Errors for an --ode-* flag without --compare-ode; otherwise the flags over
// the scene's "ode" section.
void apply_ode_flags(const OdeCliFlags& f, Scene& s);
// The help lines of these flags.
extern const char* kOdeHelp;

// --- a scene whose mechanism is in the graph format (sim/io/graph_scene.hpp),
// on the general path: simulate, render and view take its flags alike.
// The flags of a chain scene that it does not take, refused by name (InputError).
void refuse_chain_solver_flags(const SolverFlags& f);
// --compare-ode and the --ode-* flags, which `command` (render, view) does not
// take for it: refused by name.
void refuse_graph_ode_flags(const OdeCliFlags& f, const std::string& command);
// --dt, --duration, --integrator, --tol and --independent over the scene's, checked.
void apply_graph_solver_flags(const SolverFlags& f, GraphScene& s);

extern const char* kVersion;

// Every message is one readable line: control characters in names and values
// are escaped (\n, \r, \t, \xNN) and very long messages are shortened.
std::string one_line(const std::string& msg);

// The chain pack's instruction set: LOOPSIM_SIMD=off|avx2|avx512 where set,
// else the widest this CPU has. Read once; a bad value is an InputError
// naming the variable.
PackIsa simd_from_environment();

}  // namespace loopsim::cli
