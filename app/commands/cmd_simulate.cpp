// loopsim simulate SCENE [options]: integrate a scene, write a trajectory CSV.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "app/trajectory_csv.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/io/output_file.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

const std::string kHelp =
    "usage: loopsim simulate SCENE [options]\n"
    "\n"
    "Integrates SCENE (assets/scenes/<name>.json) with the minimal-coordinate\n"
    "forward dynamics and writes the trajectory as CSV.\n"
    "\n"
    "options (defaults from the scene's \"solver\" section):\n"
    "  --method " + name_list(kMethods, "|") + "          loop-constraint method (paper section 3)\n"
    "  --integrator " + name_list(kIntegrators, "|") + "\n"
    "                                   rk45: Dormand-Prince 5(4), error-controlled steps\n"
    "                                   inside every dt (dt: the output and control grid)\n"
    "  --tol X                          rk45: absolute error per step (m, rad; default 1e-9)\n"
    "  --on-defect " + name_list(kPolicies, "|") + "     a step whose energy change misses its actuator work\n"
    "                                   (default stop: exit 3)\n"
    "  --dt SECONDS                     integration step; must divide the control period\n"
    "  --duration SECONDS               simulated time (default: the scene's)\n"
    "  --projection on|off              put the dependent joints back on the loop-closure\n"
    "                                   manifold after each step (off: the paper's scheme)\n"
    "  --independent adaptive|actuated  independent joints: leave the actuated joints near\n"
    "                                   their singularities (default), or keep them (the paper)\n"
    "  --out FILE.csv                   trajectory output (default: <scene name>.csv)\n"
    "  --every N                        write every N-th step (default 1; t = 0 always)\n"
    "  --path fast|general              a fully parallel scene: the fixed-size path (default)\n"
    "                                   or the general path (its CSV as a graph scene's)\n"
    "\n"
    "With --compare-ode the CSV adds ode.* columns, dev_pos and dev_rot.\n"
    "\n"
    "A scene whose mechanism is in the graph format (any topology) runs on the general\n"
    "path: rk4 with the closure projection, held efforts; --dt, --duration, --out,\n"
    "--every and the ODE flags apply. Its CSV holds every joint's coordinate and rate,\n"
    "the energy, the work and the closure residual; with --compare-ode also ode.<joint>,\n"
    "ode.closure and dev_q (the largest joint deviation, rad or m).\n"
    "\n"
    "Environment: LOOPSIM_SIMD=off|avx2|avx512 chooses the instruction set the chains run\n"
    "on side by side (default: the widest this CPU has; off: one chain at a time); the\n"
    "summary line's simd= says which ran.\n"
    "\n";

}  // namespace

void print_warnings(const Simulation& sim) {
  const Simulation::Warnings w = sim.warnings();
  if (w.defect_steps > 0)
    std::fprintf(stderr, "loopsim: warning: %ld steps with an energy defect above solver.defect_max; the first: %s\n",
                 w.defect_steps, w.first_defect.c_str());
  if (w.balance_steps > 0)
    std::fprintf(stderr, "loopsim: warning: %ld steps with the run's energy balance above its limit; the first: %s\n",
                 w.balance_steps, w.first_balance.c_str());
  if (w.limit_steps > 0)
    std::fprintf(stderr, "loopsim: warning: %ld steps with a joint outside its range; the first: %s\n", w.limit_steps,
                 w.first_limit.c_str());
}

namespace {

// The summary line: the run, its speed, closure and energy balance; the ODE
// world's beside it (ode: null without --compare-ode).
void print_summary(const Scene& scene, const Simulation& sim, OdeComparison* ode, const ComparisonStats& stats,
                   const Snapshot& snap, const Snapshot& ode_snap, double e0, double ode_e0, long n_steps, double wall,
                   double step_seconds, const std::string& out) {
  std::printf(
      "simulate %s: %s %s dt=%g projection=%s simd=%s: %ld steps, wall %.3f s, %.0f ns/step, final closure %.2e m, "
      "energy change %.6g J (actuator work %.6g J, balance error %.2e J, largest %.2e of the motion's energy), "
      "largest step energy defect %.2e, "
      "ictm fallbacks %ld, partition switches %ld",
      scene.name.c_str(), method_name(scene.solver.method), integrator_name(scene.solver.integrator), scene.solver.dt,
      scene.solver.projection ? "on" : "off", sim.chain_pack(), n_steps, wall, 1e9 * step_seconds / std::max(1L, n_steps),
      snap.closure_pos, snap.energy - e0, snap.work, snap.energy - e0 - snap.work, sim.balance_worst(), sim.defect_worst(),
      sim.fallbacks(), sim.partition_switches());
  if (scene.solver.integrator == Integrator::Rk45)
    std::printf(", rk45 tol=%g: %ld steps, %ld rejected", scene.solver.tol, sim.rk45_steps(), sim.rk45_rejected());
  if (ode) {
    const OdeSettings& o = scene.ode;
    const std::string stepper = o.stepper == OdeStepper::World ? "world" : "quick:" + std::to_string(o.iterations);
    std::printf(
        "; ode %s dt=%g erp=%g cfm=%g drive=%s: %.0f ns/step (minimal %.0f ns/step), deviation final %.2e m %.2e rad, "
        "largest %.2e m %.2e rad, largest closure minimal %.2e m ode %.2e m, ode balance error %.2e J",
        stepper.c_str(), ode->world().dt(),
        o.erp, o.cfm, ode_drive_name(o.drive), 1e9 * ode->ode_seconds() / std::max(1L, ode->ode_steps()),
        1e9 * step_seconds / std::max(1L, n_steps), stats.last.pos, stats.last.rot, stats.largest.pos,
        stats.largest.rot, stats.closure_max, stats.ode_closure_max, ode_snap.energy - ode_e0 - ode_snap.work);
  }
  std::printf(" -> %s\n", out.c_str());
}

}  // namespace

int cmd_simulate(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs(kHelp.c_str(), stdout);
    std::fputs(cli::kOdeHelp, stdout);
    return 0;
  }
  std::string out, v, path;
  long every = 1;
  args.value("--out", out);
  args.value("--path", path);
  if (!path.empty() && path != "fast" && path != "general")
    throw InputError("--path: '" + path + "': expected fast or general");
  if (args.value("--every", v)) {
    every = cli::parse_long("--every", v);
    if (every < 1) throw InputError("--every: must be at least 1, got '" + v + "'");
  }
  const cli::SolverFlags flags = cli::read_solver_flags(args);
  const cli::OdeCliFlags ode_flags = cli::read_ode_flags(args);
  const bool compare_ode = ode_flags.compare;
  const std::vector<std::string> pos = args.positional();
  if (pos.size() != 1) throw InputError("simulate: expected one SCENE file (see loopsim simulate --help)");
  if (is_graph_scene(pos[0])) {
    if (path == "fast")
      throw InputError("--path fast: the scene's mechanism is not fully parallel; it runs on the general path only");
    return simulate_graph(pos[0], out, every, flags, ode_flags);
  }
  Scene scene = load_scene(pos[0]);
  if (path == "general") {
    cli::refuse_chain_solver_flags(flags);  // before the scene's own settings are checked: a flag overrides them
    if (!flags.integrator.empty()) parse_integrator(flags.integrator, scene.solver.integrator);
    return simulate_graph_scene(graph_scene_from_chain_scene(scene), out, every, flags, ode_flags);
  }
  cli::apply_solver_flags(flags, scene);
  cli::apply_ode_flags(ode_flags, scene);
  if (compare_ode) check_ode_rows(scene, every, ode_flags.values.dt.empty() ? scene.file + ": field 'ode.dt'" : "--ode-dt");
  if (out.empty()) out = scene.name + ".csv";
  check_output_file("--out", out);

  std::unique_ptr<Simulation> sim = make_simulation(scene, cli::simd_from_environment());
  std::unique_ptr<OdeComparison> ode;
  if (compare_ode) ode = std::make_unique<OdeComparison>(*sim);
  TrajectoryCsv csv(out, sim->dof(), sim->body_names(), compare_ode, "--out");
  Snapshot snap, ode_snap;
  ComparisonStats stats;
  // With the ODE world: both observed at every instant they share (the
  // largest deviation and closure are over all of them, not only the rows).
  auto observe = [&] {
    sim->observe(snap);
    if (ode) ode->world().observe(ode_snap);
    stats.record(snap, ode ? &ode_snap : nullptr);
  };
  observe();
  csv.write(snap, ode ? &ode_snap : nullptr);
  const double e0 = snap.energy, ode_e0 = ode_snap.energy;
  const long n_steps = std::lround(scene.duration / scene.solver.dt);
  double step_seconds = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  InterruptGuard interrupt;
  try {
    for (long i = 1; i <= n_steps && !interrupt.interrupted(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      sim->step();
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool row = i % every == 0 || i == n_steps;
      if (ode) {
        ode->follow();
        if (ode->aligned()) observe();
      } else if (row) {
        observe();
      }
      if (row) csv.write(snap, ode ? &ode_snap : nullptr);
    }
  } catch (const SimulationError&) {
    csv.flush();
    print_warnings(*sim);  // the warnings of the steps before the stop
    throw;
  }
  if (interrupt.interrupted()) {
    csv.close();
    std::fprintf(stderr, "loopsim: interrupted at t = %.6f s: %s holds the rows until then\n", sim->time(),
                 out.c_str());
    return 130;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  csv.close();  // a write failure (disk full) is WriteError, exit 1, before any success line
  sim->observe(snap);
  print_summary(scene, *sim, ode.get(), stats, snap, ode_snap, e0, ode_e0, n_steps, wall, step_seconds, out);
  print_warnings(*sim);
  return 0;
}

}  // namespace loopsim
