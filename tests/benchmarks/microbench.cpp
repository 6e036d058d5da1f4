// Google Benchmark: one forward-dynamics evaluation (state in, phi_a_ddot
// out) and one full integrator step, per method and mechanism; and the
// loop-constraint evaluation alone (paper step 2) against the open-chain
// dynamics (step 1) it is said to be dominated by.
#include <benchmark/benchmark.h>

#include "sim/step/simulator.hpp"
#include "sim/io/scene_file.hpp"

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
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
