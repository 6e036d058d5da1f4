// loopsim simulate SCENE [options]: integrate a scene, write a trajectory CSV.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/trajectory_csv.hpp"
#include "sim/error.hpp"
#include "sim/simulation.hpp"

namespace loopsim {
namespace {

const char* kHelp =
    "usage: loopsim simulate SCENE [options]\n"
    "\n"
    "Integrates SCENE (assets/scenes/<name>.json) with the minimal-coordinate\n"
    "forward dynamics and writes the trajectory as CSV.\n"
    "\n"
    "options (defaults from the scene's \"solver\" section):\n"
    "  --method ictm|hocm|pcdm          loop-constraint method (paper section 3)\n"
    "  --integrator euler|symplectic-euler|rk4\n"
    "  --dt SECONDS                     integration step; must divide the control period\n"
    "  --duration SECONDS               simulated time (default: the scene's)\n"
    "  --projection on|off              put the dependent joints back on the loop-closure\n"
    "                                   manifold after each step (off: the paper's scheme)\n"
    "  --out FILE.csv                   trajectory output (default: <scene name>.csv)\n"
    "  --every N                        write every N-th step (default 1; t = 0 always)\n";

}  // namespace

int cmd_simulate(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  std::string out, v;
  long every = 1;
  args.value("--out", out);
  if (args.value("--every", v)) {
    every = cli::parse_long("--every", v);
    if (every < 1) throw InputError("--every: must be at least 1, got '" + v + "'");
  }
  const cli::SolverFlags flags = cli::read_solver_flags(args);
  const std::vector<std::string> pos = args.positional();
  if (pos.size() != 1) throw InputError("simulate: expected one SCENE file (see loopsim simulate --help)");
  Scene scene = load_scene(pos[0]);
  cli::apply_solver_flags(flags, scene);
  if (out.empty()) out = scene.name + ".csv";

  std::unique_ptr<Simulation> sim = make_simulation(scene);
  TrajectoryCsv csv(out, sim->dof(), sim->body_names());
  Snapshot snap;
  sim->observe(snap);
  csv.write(snap);
  const double e0 = snap.energy;
  const long n_steps = std::lround(scene.duration / scene.solver.dt);
  double step_seconds = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  try {
    for (long i = 1; i <= n_steps; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      sim->step();
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (i % every == 0 || i == n_steps) {
        sim->observe(snap);
        csv.write(snap);
      }
    }
  } catch (const SimulationError&) {
    csv.flush();
    throw;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sim->observe(snap);
  std::printf(
      "simulate %s: %s %s dt=%g projection=%s: %ld steps, wall %.3f s, %.0f ns/step, final closure %.2e m, "
      "energy change %.6g J (actuator work %.6g J, balance error %.2e J), ictm fallbacks %ld, partition switches %ld -> %s\n",
      scene.name.c_str(), method_name(scene.solver.method), integrator_name(scene.solver.integrator), scene.solver.dt,
      scene.solver.projection ? "on" : "off", n_steps, wall, 1e9 * step_seconds / std::max(1L, n_steps),
      snap.closure_pos, snap.energy - e0, snap.work, snap.energy - e0 - snap.work, sim->fallbacks(), sim->partition_switches(), out.c_str());
  return 0;
}

}  // namespace loopsim
