// loopsim simulate for a scene whose mechanism is in the graph format
// (sim/io/graph_scene.hpp): the general path's minimal-coordinate dynamics,
// stepped by GraphSimulator (rk4 and the loop-closure projection). The CSV
// has a row per step written: t, every joint's coordinate and rate, the
// energy, the work of the held efforts and the closure residual; the summary
// line gives the energy balance as the chain path's does.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <unistd.h>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/output_file.hpp"
#include "sim/model/error.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

// The flags of a chain scene that the general path does not take.
void refuse_chain_flags(const cli::SolverFlags& f) {
  const std::pair<const char*, const std::string*> only_chains[] = {
      {"--method", &f.method},         {"--projection", &f.projection}, {"--independent", &f.independent},
      {"--tol", &f.tol},               {"--on-defect", &f.on_defect}};
  for (const auto& [flag, value] : only_chains)
    if (!value->empty())
      throw InputError(std::string(flag) + ": a graph mechanism runs the general path (rk4, projection on)");
  if (!f.integrator.empty() && f.integrator != "rk4")
    throw InputError("--integrator: '" + f.integrator + "': a graph mechanism steps with rk4 for now");
}

class GraphCsv {
 public:
  GraphCsv(const std::string& path, const GraphMechanism& g) : path_(path), fd_(open_in_place(path, true, "--out")) {
    text_ = "t";
    for (const GraphJoint& j : g.joints) text_ += "," + j.name;
    for (const GraphJoint& j : g.joints) text_ += "," + j.name + ".rate";
    text_ += ",energy,work,closure\n";
  }
  ~GraphCsv() {
    if (fd_ >= 0) ::close(fd_);
  }
  // A whole row or nothing: a non-finite cell is SimulationError, and the
  // rows before it stay.
  void row(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double e, double w, double closure) {
    char buf[40];
    row_.clear();
    auto cell = [&](double v) {
      if (!std::isfinite(v)) throw SimulationError("diverged: a non-finite value at t = " + std::to_string(t) + " s");
      std::snprintf(buf, sizeof buf, ",%.17g", v);
      row_ += buf;
    };
    std::snprintf(buf, sizeof buf, "%.17g", t);
    row_ += buf;
    for (double v : q) cell(v);
    for (double v : qd) cell(v);
    cell(e);
    cell(w);
    cell(closure);
    text_ += row_;
    text_ += "\n";
    if (text_.size() > (64u << 10)) flush();
  }
  void flush() {
    write_all(fd_, text_.data(), text_.size(), path_);
    text_.clear();
  }
  void close() {
    flush();
    close_checked(fd_, path_);
    fd_ = -1;
  }

 private:
  std::string path_, text_, row_;
  int fd_;
};

}  // namespace

int simulate_graph(const std::string& scene_path, std::string out, long every, const cli::SolverFlags& flags) {
  refuse_chain_flags(flags);
  GraphScene scene = load_graph_scene(scene_path);
  if (!flags.dt.empty()) scene.dt = cli::parse_double("--dt", flags.dt);
  if (!flags.duration.empty()) scene.duration = cli::parse_double("--duration", flags.duration);
  if (!(scene.dt > 0 && scene.dt <= 0.1)) throw InputError("--dt: must lie in (0, 0.1] s");
  if (!(scene.duration > 0 && scene.duration / scene.dt <= 1e9)) throw InputError("--duration: must be positive, at most 1e9 steps");
  const GraphMechanism& g = scene.mechanism.mechanism;
  GraphSimulator sim(g, scene.gravity, scene.dt, scene.mechanism.home);
  std::vector<std::pair<int, double>> given;
  for (const auto& [name, v] : scene.initial_rates)
    for (int j = 0; j < g.coordinates(); ++j)
      if (g.joints[j].name == name) given.emplace_back(j, v);
  sim.set_joint_rates(given);
  if (out.empty()) out = scene.name + ".csv";
  check_output_file("--out", out);
  GraphCsv csv(out, g);
  const GraphSimulator::Observation start = sim.observe();
  const double e0 = start.energy;
  double work = 0.0, closure_max = start.closure, ke_peak = start.kinetic, e1 = e0;
  csv.row(0.0, sim.q(), start.qd, e0, 0.0, closure_max);
  const long n_steps = std::lround(scene.duration / scene.dt);
  double step_seconds = 0.0;
  InterruptGuard interrupt;
  try {
    for (long i = 1; i <= n_steps && !interrupt.interrupted(); ++i) {
      const Eigen::VectorXd q_before = sim.q();
      const auto t0 = std::chrono::steady_clock::now();
      sim.step(scene.efforts);
      step_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      work += scene.efforts.dot(sim.q() - q_before);  // held efforts: exact over the step
      if (i % every == 0 || i == n_steps) {
        const GraphSimulator::Observation o = sim.observe();
        closure_max = std::max(closure_max, o.closure);
        ke_peak = std::max(ke_peak, o.kinetic);
        e1 = o.energy;
        csv.row(sim.time(), sim.q(), o.qd, o.energy, work, o.closure);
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
  std::printf("simulate %s: general path (graph: %d joints, %zu loop%s, %d DOF) rk4 dt=%g projection=on: %ld steps, "
              "%.0f ns/step, largest closure %.2e, energy change %.6g J (work %.6g J, balance error %.3g J, %.3g of "
              "the largest kinetic energy), partition switches %ld -> %s\n",
              scene.name.c_str(), g.coordinates(), g.cuts.size(), g.cuts.size() == 1 ? "" : "s", sim.data().dof, scene.dt, sim.steps(),
              1e9 * step_seconds / std::max(1L, sim.steps()), closure_max, e1 - e0, work, balance,
              ke_peak > 0 ? std::abs(balance) / ke_peak : 0.0, sim.partition_switches(), out.c_str());
  return 0;
}

}  // namespace loopsim
