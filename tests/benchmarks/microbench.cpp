// Google Benchmark: one forward-dynamics evaluation (state in, phi_a_ddot
// out) and one full integrator step, per method and mechanism; and the
// loop-constraint evaluation alone (paper step 2) against the open-chain
// dynamics (step 1) it is said to be dominated by. The general path
// (Graph/...): one forward-dynamics evaluation and one step (with the
// efforts of its law) on every shipped graph scene, on the reference
// mechanisms written as graphs (against ForwardDynamics/.../hocm of the fast
// path), and on the families of sim/model/graph_families.hpp, a ladder of
// k = 1..16 four-bar loops and a platform on N = 3..12 UPS legs (how the cost
// grows with the loops), the cases `loopsim bench --graph --scaling` times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "app/bench/bench_graph.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/scene_file.hpp"
#include "sim/model/graph_from_chains.hpp"
#include "sim/step/graph_simulator.hpp"
#include "sim/step/simulator.hpp"

namespace loopsim {
namespace {

Scene scene(const char* name) { return load_scene(std::string(LOOPSIM_ASSETS) + "/scenes/" + name + ".json"); }

template <int N>
void BM_ForwardDynamics(benchmark::State& st, const char* name, Method method) {
  Scene s = scene(name);
  s.solver.method = method;
  Simulator<N> sim(s);
  for (int i = 0; i < 100; ++i) sim.step();  // a moving state
  ConstraintSettings cs = sim.constraint_settings();
  const PhiVector<N> phi = sim.phi();
  const JointVector<N> qd = sim.qd_a(), tau = sim.tau();
  for (auto _ : st) {
    forward_dynamics(sim.model(), sim.data(), cs, s.gravity, phi, qd, tau);
    benchmark::DoNotOptimize(sim.data().qdd_a);
  }
}

template <int N>
void BM_Step(benchmark::State& st, const char* name, Method method, Integrator integ, bool projection) {
  Scene s = scene(name);
  s.solver.method = method;
  s.solver.integrator = integ;
  s.solver.projection = projection;
  s.duration = 1e5;  // long enough for any benchmark, within the 1e9-step bound
  Simulator<N> sim(s);
  for (auto _ : st) sim.step();
}

template <int N>
void BM_LoopConstraints(benchmark::State& st, const char* name, Method method) {
  Scene s = scene(name);
  Simulator<N> sim(s);
  for (int i = 0; i < 100; ++i) sim.step();
  ConstraintSettings cs;
  cs.method = method;
  Data<N>& d = sim.data();
  kinematics(sim.model(), d, cs, sim.phi(), sim.qd_a());
  for (auto _ : st) {
    loop_constraints_first_order(sim.model(), d, cs, sim.phi());
    loop_constraints_second_order(sim.model(), d, cs, sim.phi());
    benchmark::DoNotOptimize(d.Gd_p);
  }
}

template <int N>
void BM_OpenChainDynamics(benchmark::State& st, const char* name) {
  Scene s = scene(name);
  Simulator<N> sim(s);
  for (int i = 0; i < 100; ++i) sim.step();
  Data<N>& d = sim.data();
  ConstraintSettings cs;
  kinematics(sim.model(), d, cs, sim.phi(), sim.qd_a());
  for (auto _ : st) {
    for (int r = 0; r < N; ++r)
      chain_dynamics(sim.model().chains[r], d.frames[r], d.motion[r], s.gravity, d.M[r], d.C[r]);
    benchmark::DoNotOptimize(d.C);
  }
}

// A moving state of the case (50 steps under its efforts), then one
// evaluation per iteration.
void BM_GraphForwardDynamics(benchmark::State& st, const GraphCase& c) {
  GraphSimulator sim = c.sim;
  std::optional<GraphEfforts> law = c.law;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(sim.mechanism().coordinates());
  for (int i = 0; i < 50; ++i) {
    graph_case_efforts(c, sim, law, tau);
    sim.step(tau);
  }
  graph_case_efforts(c, sim, law, tau);
  const Eigen::VectorXd q = sim.q(), qd_a = sim.qd_a();
  for (auto _ : st) {
    graph_forward_dynamics(sim.mechanism(), sim.data(), c.gravity, q, qd_a, tau);
    benchmark::DoNotOptimize(sim.data().qdd_a);
  }
  st.counters["joints"] = sim.mechanism().coordinates();
  st.counters["loops"] = static_cast<double>(sim.mechanism().cuts.size());
  st.counters["dof"] = sim.data().dof;
}

// One step and its efforts per iteration; a scene starts again from its
// start state at the end of its duration (outside the timing).
void BM_GraphStep(benchmark::State& st, const GraphCase& c) {
  GraphSimulator sim = c.sim;
  std::optional<GraphEfforts> law = c.law;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(sim.mechanism().coordinates());
  long steps = 0;
  for (auto _ : st) {
    if (c.max_steps > 0 && steps == c.max_steps) {
      st.PauseTiming();
      sim = c.sim;
      law = c.law;
      steps = 0;
      st.ResumeTiming();
    }
    graph_case_efforts(c, sim, law, tau);
    sim.step(tau);
    ++steps;
  }
  st.counters["joints"] = sim.mechanism().coordinates();
  st.counters["loops"] = static_cast<double>(sim.mechanism().cuts.size());
}

// A reference mechanism as a graph, at its scene's start pose.
GraphSimulator reference_as_graph(const char* scene_name) {
  const Scene s = scene(scene_name);
  const MechanismDesc& m = s.mechanism;
  const ChainGraphIndex ix = chain_graph_index(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(0);
  auto at_start = [&](auto& sim) {
    const int n = static_cast<int>(m.chains.size());
    q.setZero(n * n);
    for (int r = 0; r < n; ++r)
      for (int j = 0; j < n; ++j) q[ix.chain_joint(r, j)] = sim.phi()[r * n + j];
  };
  if (m.task == TaskSpace::Planar) {
    Simulator<3> sim(s);
    at_start(sim);
  } else {
    Simulator<6> sim(s);
    at_start(sim);
  }
  return GraphSimulator(graph_from_chains(m), s.gravity, s.solver.dt, q);
}

void register_graph() {
  using benchmark::RegisterBenchmark;
  // Each case is built once, when its benchmark first runs.
  auto add = [](const std::string& name, std::function<GraphCase()> make) {
    auto made = std::make_shared<std::optional<GraphCase>>();
    auto get = [made, make]() -> const GraphCase& {
      if (!*made) made->emplace(make());
      return **made;
    };
    RegisterBenchmark(("Graph/ForwardDynamics/" + name).c_str(), [get](benchmark::State& st) { BM_GraphForwardDynamics(st, get()); });
    RegisterBenchmark(("Graph/Step/" + name + "/rk4").c_str(), [get](benchmark::State& st) { BM_GraphStep(st, get()); });
  };
  std::vector<std::string> scenes;
  for (const auto& e : std::filesystem::directory_iterator(std::string(LOOPSIM_ASSETS) + "/scenes"))
    if (is_graph_scene(e.path().string())) scenes.push_back(e.path().string());
  std::sort(scenes.begin(), scenes.end());
  for (const std::string& p : scenes) add(std::filesystem::path(p).stem().string(), [p] { return graph_scene_case(p); });
  for (const char* name : {"shoulder-track", "stewart-track"}) {
    const std::string n = name;
    RegisterBenchmark(("Graph/ForwardDynamics/" + n + "-as-graph").c_str(), [=](benchmark::State& st) {
      GraphCase c("", "", reference_as_graph(n.c_str()), scene(n.c_str()).gravity);
      c.stiffness = c.home = Eigen::VectorXd::Zero(c.sim.mechanism().coordinates());
      BM_GraphForwardDynamics(st, c);
    });
  }
  for (int k = 1; k <= 16; ++k) add("ladder/" + std::to_string(k), [k] { return graph_family_case("ladder-" + std::to_string(k), four_bar_ladder_member(k)); });
  for (int legs = 3; legs <= 12; ++legs)
    add("ups/" + std::to_string(legs), [legs] { return graph_family_case("ups-" + std::to_string(legs), ups_platform_member(legs)); });
}

const std::pair<const char*, Method> kMethods[] = {{"ictm", Method::Ictm}, {"hocm", Method::Hocm}, {"pcdm", Method::Pcdm}};

void register_all() {
  using benchmark::RegisterBenchmark;
  for (const auto& [tag, m] : kMethods) {
    const Method method = m;
    const std::string t = tag;
    RegisterBenchmark(("ForwardDynamics/shoulder/" + t).c_str(), [=](benchmark::State& st) { BM_ForwardDynamics<3>(st, "shoulder-track", method); });
    RegisterBenchmark(("ForwardDynamics/stewart/" + t).c_str(), [=](benchmark::State& st) { BM_ForwardDynamics<6>(st, "stewart-track", method); });
    RegisterBenchmark(("LoopConstraints/shoulder/" + t).c_str(), [=](benchmark::State& st) { BM_LoopConstraints<3>(st, "shoulder-track", method); });
    RegisterBenchmark(("LoopConstraints/stewart/" + t).c_str(), [=](benchmark::State& st) { BM_LoopConstraints<6>(st, "stewart-track", method); });
  }
  RegisterBenchmark("OpenChainDynamics/shoulder", [](benchmark::State& st) { BM_OpenChainDynamics<3>(st, "shoulder-track"); });
  RegisterBenchmark("OpenChainDynamics/stewart", [](benchmark::State& st) { BM_OpenChainDynamics<6>(st, "stewart-track"); });
  const std::pair<const char*, Integrator> integs[] = {
      {"euler", Integrator::Euler}, {"symplectic-euler", Integrator::SymplecticEuler}, {"heun", Integrator::Heun},
      {"bs3", Integrator::Bs3},     {"rk4", Integrator::Rk4}};
  for (const auto& [tag, m] : kMethods)
    for (const auto& [itag, integ] : integs)
      for (bool proj : {false, true}) {
        const Method method = m;
        const Integrator in = integ;
        const std::string suffix = std::string(tag) + "/" + itag + (proj ? "/projection" : "");
        RegisterBenchmark(("Step/shoulder/" + suffix).c_str(), [=](benchmark::State& st) { BM_Step<3>(st, "shoulder-track", method, in, proj); });
        RegisterBenchmark(("Step/stewart/" + suffix).c_str(), [=](benchmark::State& st) { BM_Step<6>(st, "stewart-track", method, in, proj); });
      }
}

}  // namespace
}  // namespace loopsim

int main(int argc, char** argv) {
  loopsim::register_all();
  loopsim::register_graph();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
