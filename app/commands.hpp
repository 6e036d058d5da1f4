// The loopsim commands. Each returns the process exit code:
// 0 success, 2 bad input (scene, mechanism, flags), 3 the simulation failed
// (render also: 1 writing failed, 130 interrupted).
#pragma once

#include <string>

namespace loopsim {

int cmd_simulate(int argc, char** argv);
int cmd_inspect(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_render(int argc, char** argv);
// Executes loopsim-view (app/view/), the window, with the same arguments.
int cmd_view(int argc, char** argv);

// Every command: `loopsim --help` lists them from this table and main
// dispatches through it, so the two cannot drift apart.
struct Command {
  const char* name;
  const char* args;     // what follows the name in the usage line
  const char* summary;  // one line
  int (*run)(int argc, char** argv);
};
inline constexpr Command kCommands[] = {
    {"simulate", "SCENE", "integrate a scene and write its trajectory CSV", cmd_simulate},
    {"inspect", "SCENE | MECHANISM", "print the mechanism summary and its conditioning", cmd_inspect},
    {"render", "SCENE", "simulate a scene and draw its frames (PNG, MP4) off-screen", cmd_render},
    {"view", "SCENE", "the interactive window: watch, tune and record a scene", cmd_view},
    {"bench", "", "speed against error of every method, integrator and step; op counts", cmd_bench},
};

// inspect for a mechanism file in the graph format (inspect_graph.cpp).
int inspect_graph(const std::string& path);
namespace cli {
struct SolverFlags;
struct OdeCliFlags;
}
// simulate for a scene whose mechanism is in the graph format (simulate_graph.cpp).
int simulate_graph(const std::string& scene_path, std::string out, long every, const cli::SolverFlags& flags,
                   const cli::OdeCliFlags& ode_flags);
// The same for a scene already read: a graph scene, or a chain scene made
// one by graph_scene_from_chain_scene (`simulate SCENE --path general`);
// the caller has refused the chain-only flags (cli::refuse_chain_solver_flags).
struct GraphScene;
int simulate_graph_scene(GraphScene scene, std::string out, long every, const cli::SolverFlags& flags,
                         const cli::OdeCliFlags& ode_flags);

class Simulation;
// One stderr line per check that warned (simulator.hpp: energy defect, joint ranges).
void print_warnings(const Simulation& sim);

}  // namespace loopsim
