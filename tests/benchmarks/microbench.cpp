// Google Benchmark: one forward-dynamics evaluation (state in, phi_a_ddot
// out) and one full integrator step, per method and mechanism; and the
// loop-constraint evaluation alone (paper step 2) against the open-chain
// dynamics (step 1) it is said to be dominated by. The general path
// (Graph/...): one forward-dynamics evaluation and one step on the graph
// examples, on the reference mechanisms written as graphs (against
// ForwardDynamics/.../hocm of the fast path), and on ladders of 1..16
// four-bar loops (how the cost grows with the loops).
#include <benchmark/benchmark.h>

#include "../sim/graph_ladder.hpp"
#include "sim/io/graph_io.hpp"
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

// A moving state of `sim`, then one evaluation (or one step) per iteration.
void BM_GraphForwardDynamics(benchmark::State& st, GraphSimulator sim) {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(sim.mechanism().coordinates());
  for (int i = 0; i < 50; ++i) sim.step(tau);
  const Eigen::VectorXd q = sim.q(), qd_a = sim.qd_a();
  const Eigen::Vector3d g(0, -9.81, 0);
  for (auto _ : st) {
    graph_forward_dynamics(sim.mechanism(), sim.data(), g, q, qd_a, tau);
    benchmark::DoNotOptimize(sim.data().qdd_a);
  }
  st.counters["joints"] = sim.mechanism().coordinates();
  st.counters["dof"] = sim.data().dof;
}

void BM_GraphStep(benchmark::State& st, GraphSimulator sim) {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(sim.mechanism().coordinates());
  for (auto _ : st) sim.step(tau);
  st.counters["joints"] = sim.mechanism().coordinates();
}

GraphSimulator graph_file(const char* name) {
  const GraphFile f = load_graph_file(std::string(LOOPSIM_ASSETS) + "/mechanisms/" + name + ".json");
  GraphSimulator sim(f.mechanism, Eigen::Vector3d(0, -9.81, 0), 1e-3, f.home);
  Eigen::VectorXd v = Eigen::VectorXd::Constant(sim.data().dof, 1.0);
  sim.set_independent_rates(v);
  return sim;
}

GraphSimulator ladder(int k) {
  GraphSimulator sim(test::ladder(k), Eigen::Vector3d(0, -9.81, 0), 1e-3, test::ladder_home(k));
  sim.set_independent_rates(Eigen::VectorXd::Constant(k, 0.3));
  return sim;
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
  for (const char* name : {"four_bar", "five_bar"}) {
    const std::string n = name;
    RegisterBenchmark(("Graph/ForwardDynamics/" + n).c_str(), [=](benchmark::State& st) { BM_GraphForwardDynamics(st, graph_file(n.c_str())); });
    RegisterBenchmark(("Graph/Step/" + n + "/rk4").c_str(), [=](benchmark::State& st) { BM_GraphStep(st, graph_file(n.c_str())); });
  }
  for (const char* name : {"shoulder-track", "stewart-track"}) {
    const std::string n = name;
    RegisterBenchmark(("Graph/ForwardDynamics/" + n).c_str(), [=](benchmark::State& st) { BM_GraphForwardDynamics(st, reference_as_graph(n.c_str())); });
  }
  for (int k : {1, 2, 4, 8, 16})
    RegisterBenchmark(("Graph/ForwardDynamics/ladder/" + std::to_string(k)).c_str(), [=](benchmark::State& st) { BM_GraphForwardDynamics(st, ladder(k)); });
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
