// loopsim simulate for a scene whose mechanism is in the graph format
// (sim/io/graph_scene.hpp): the general path's minimal-coordinate dynamics,
// stepped by GraphSimulator (rk4 or rk45, and the loop-closure projection)
// under the scene's law (GraphEfforts: efforts distributed by eqs 56-59 where
// the actuation is redundant). The CSV has a row per step written: t, every
// joint's coordinate and rate, each actuated joint's effort (a law other than
// none), the energy, the work of the held efforts and the closure residual;
// the summary line gives the energy balance as the chain path's does. With
// --compare-ode the graph's ODE world (sim/ode/graph_ode_world.hpp) steps
// alongside from the same closed start under the same efforts (the general
// path's, held over each of its steps); the CSV adds its joint coordinates,
// its closure and their largest deviation from the general path's, and the
// summary line their largest values.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <unistd.h>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/graph_csv.hpp"
#include "app/interrupt.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/output_file.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/graph_ode_world.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_range_check.hpp"
#include "app/graph_scene_start.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {

namespace {

// The ODE world beside the general path: its settings from the --ode-* flags
// (a graph scene has no "ode" section), its step dividing the output rows.
struct GraphOdeRun {
  std::unique_ptr<GraphOdeWorld> world;
  OdeSettings settings;
  double seconds = 0.0;                     // wall time inside GraphOdeWorld::step
  double dev_last = 0.0, dev_max = 0.0;     // largest |q - q_ode| over the joints, rad or m
  double closure_max = 0.0;                 // the ODE world's largest closure residual

  // Steps until it has caught up with t; true where both are at t.
  bool follow(double t) {
    const double slack = 1e-6 * world->dt();
    while (world->time() < t - slack) {
      const auto t0 = std::chrono::steady_clock::now();
      world->step();
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return std::abs(world->time() - t) < slack;
  }
  // Records the deviation and the ODE closure at a shared instant.
  double record(const Eigen::VectorXd& q) {
    dev_last = (q - world->q()).cwiseAbs().maxCoeff();
    dev_max = std::max(dev_max, dev_last);
    const double c = world->closure();
    closure_max = std::max(closure_max, c);
    return c;
  }
};

double graph_ode_step(const cli::OdeCliFlags& f, const GraphScene& scene, long every, OdeSettings& settings) {
  const OdeFlags& v = f.values;
  if (!(v.stepper + v.iterations + v.erp + v.cfm + v.dt + v.drive).empty() && !f.compare)
    throw InputError("--ode-*: the ODE options need --compare-ode");
  loopsim::apply_ode_flags(v, settings);
  const double dt = settings.dt > 0.0 ? settings.dt : scene.dt;
  if (!f.compare) return dt;
  const long n_steps = std::lround(scene.duration / scene.dt);
  for (const double interval : {static_cast<double>(every) * scene.dt, static_cast<double>(n_steps) * scene.dt}) {
    const double n = interval / dt;
    if (std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
      throw InputError("--ode-dt: the ODE time step " + std::to_string(dt) +
                       " s must divide the output interval (--every x dt = " + std::to_string(every * scene.dt) +
                       " s) and the duration");
  }
  if (!(scene.duration / dt <= 1e9)) throw InputError("--ode-dt: more than 1e9 ODE steps over the duration");
  return dt;
}

}  // namespace

int simulate_graph(const std::string& scene_path, std::string out, long every, const cli::SolverFlags& flags,
                   const cli::OdeCliFlags& ode_flags) {
  cli::refuse_chain_solver_flags(flags);
  return simulate_graph_scene(load_graph_scene(scene_path), std::move(out), every, flags, ode_flags);
}

int simulate_graph_scene(GraphScene scene, std::string out, long every, const cli::SolverFlags& flags,
                         const cli::OdeCliFlags& ode_flags) {
  cli::apply_graph_solver_flags(flags, scene);  // its callers have refused the chain-only flags
  GraphOdeRun ode;
  const double ode_dt = graph_ode_step(ode_flags, scene, every, ode.settings);
  const GraphMechanism& g = scene.mechanism.mechanism;
  const std::unique_ptr<GraphSimulator> started = start_graph_simulator(scene);
  GraphSimulator& sim = *started;
  const std::vector<std::pair<int, double>> given = graph_initial_rates(scene);
  GraphEfforts law(g, scene.law, sim.q(), sim.data().dof);
  if (out.empty()) out = scene.name + ".csv";
  check_output_file("--out", out);
  const GraphSimulator::Observation start = sim.observe();
  if (ode_flags.compare) {
    ode.world = std::make_unique<GraphOdeWorld>(g, scene.gravity, sim.q(), start.qd, ode_dt, ode.settings);
  }
  const bool effort_columns = scene.law.kind != GraphLaw::Kind::None;
  GraphCsv csv(out, g, effort_columns ? law.actuated() : std::vector<int>{}, ode.world != nullptr);
  const double e0 = start.energy;
  double work = 0.0, closure_max = start.closure, ke_peak = start.kinetic, e1 = e0;
  Eigen::VectorXd tau = law.evaluate(sim), q_before;
  if (ode.world) {
    const double c = ode.record(sim.q());
    csv.row(0.0, sim.q(), start.qd, tau, e0, 0.0, closure_max, &ode.world->q(), c);
  } else {
    csv.row(0.0, sim.q(), start.qd, tau, e0, 0.0, closure_max);
  }
  const long n_steps = std::lround(scene.duration / scene.dt);
  double step_seconds = 0.0;
  InterruptGuard interrupt;
  GraphRangeCheck ranges(scene.limits);
  try {
    for (long i = 1; i <= n_steps && !interrupt.interrupted(); ++i) {
      q_before = sim.q();
      if (ode.world) ode.world->set_efforts(tau);  // held over this step in both worlds
      const auto t0 = std::chrono::steady_clock::now();
      sim.step(tau);
      ranges.after_step(sim);
      work += tau.dot(sim.q() - q_before);  // held efforts: exact over the step
      tau = law.evaluate(sim);              // the next step's, as the row shows them
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool aligned = ode.world && ode.follow(sim.time());
      double ode_closure = 0.0;
      if (aligned) ode_closure = ode.record(sim.q());
      if (i % every == 0 || i == n_steps) {
        const GraphSimulator::Observation o = sim.observe();
        closure_max = std::max(closure_max, o.closure);
        ke_peak = std::max(ke_peak, o.kinetic);
        e1 = o.energy;
        csv.row(sim.time(), sim.q(), o.qd, tau, o.energy, work, o.closure, aligned ? &ode.world->q() : nullptr,
                ode_closure);
      }
    }
  } catch (const SimulationError&) {
    csv.flush();
    throw;
  }
  csv.close();
  if (interrupt.interrupted()) {
    std::fprintf(stderr, "loopsim: interrupted at t = %.6f s: %s holds the rows until then\n", sim.time(), out.c_str());
    return 130;
  }
  const double balance = e1 - e0 - work;  // e1: the last step's row (every last step has one)
  char solver[96], actuation[200] = "";
  if (sim.rk45())
    std::snprintf(solver, sizeof solver, "rk45 tol=%g dt=%g (%ld steps taken, %ld rejected)", scene.tol, scene.dt,
                  sim.rk45_accepted(), sim.rk45_rejected());
  else
    std::snprintf(solver, sizeof solver, "rk4 dt=%g", scene.dt);
  if (law.distributes())
    std::snprintf(actuation, sizeof actuation, ", efforts of %zu actuated joints over %d DOF distributed by minimum "
                  "weighted norm (eqs 56-59)", law.actuated().size(), sim.data().dof);
  if (scene.law.has_limits())
    std::snprintf(actuation + std::strlen(actuation), sizeof actuation - std::strlen(actuation),
                  ", peak effort %.3g of its half range from the middle (%ld evaluations beyond a limit)",
                  law.peak_limit_use(), law.beyond_limits());
  std::printf("simulate %s: general path (graph: %d joints, %zu loop%s, %d DOF) pcdm on every loop, %s "
              "projection=on: %ld steps, "
              "%.0f ns/step, initial rates %s, largest closure %.2e, energy change %.6g J (work %.6g J, balance "
              "error %.3g J, %.3g of the largest kinetic energy), partition switches %ld%s",
              scene.name.c_str(), g.coordinates(), g.cuts.size(), g.cuts.size() == 1 ? "" : "s", sim.data().dof,
              solver, sim.steps(), 1e9 * step_seconds / std::max(1L, sim.steps()),
              given.size() == static_cast<size_t>(g.coordinates()) ? "as given"
              : given.empty() ? "zero"
                              : "the least-norm closed rates matching the given ones",
              closure_max, e1 - e0, work, balance, ke_peak > 0 ? std::abs(balance) / ke_peak : 0.0,
              sim.partition_switches(), actuation);
  if (ode.world) {
    const OdeSettings& o = ode.settings;
    const std::string stepper = o.stepper == OdeStepper::World ? "world" : "quick:" + std::to_string(o.iterations);
    std::printf("; ode %s dt=%g erp=%g cfm=%g: %.0f ns/step, joint deviation final %.2e largest %.2e (rad or m), "
                "largest closure ode %.2e",
                stepper.c_str(), ode.world->dt(), o.erp, o.cfm, 1e9 * ode.seconds / std::max(1L, ode.world->steps()),
                ode.dev_last, ode.dev_max, ode.closure_max);
    if (ode.world->stand_in_bodies() > 0)
      std::printf(" (%d massless bod%s with a stand-in mass)", ode.world->stand_in_bodies(),
                  ode.world->stand_in_bodies() == 1 ? "y" : "ies");
  }
  std::printf(" -> %s\n", out.c_str());
  if (const std::string w = ranges.warning(); !w.empty()) std::fprintf(stderr, "loopsim: %s\n", w.c_str());
  return 0;
}

}  // namespace loopsim
