// Whole runs of the reference scenarios: energy conservation through the
// hard case, drift of the paper's explicit scheme, work-energy balance and
// agreement of the three methods along the trajectory.
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace loopsim {
namespace {

struct RunResult {
  std::vector<Eigen::Vector3d> platform;  // every step
  double energy_start = 0, energy_end = 0, work = 0, closure_max = 0;
  long fallbacks = 0, switches = 0;
  double worst_chain_rcond = 1.0;
};

template <int N>
RunResult run(Scene s, Method method, Integrator integ, double dt, bool projection) {
  s.solver.method = method;
  s.solver.integrator = integ;
  s.solver.dt = dt;
  s.solver.projection = projection;
  Simulator<N> sim(s);
  RunResult out;
  Snapshot snap;
  sim.observe(snap);
  out.energy_start = snap.energy;
  const long n = std::lround(s.duration / dt);
  for (long i = 0; i < n; ++i) {
    sim.step();
    sim.observe(snap);
    out.platform.push_back(snap.bodies[0].x);
    out.closure_max = std::max(out.closure_max, snap.closure_pos);
  }
  out.energy_end = snap.energy;
  out.work = snap.work;
  out.fallbacks = sim.fallbacks();
  out.switches = sim.partition_switches();
  out.worst_chain_rcond = sim.worst_rcond_chain();
  return out;
}

double largest_deviation(const RunResult& a, const RunResult& b) {
  double worst = 0;
  for (size_t i = 0; i < a.platform.size(); ++i) worst = std::max(worst, (a.platform[i] - b.platform[i]).norm());
  return worst;
}

// shoulder-coast: no actuation, no gravity; chains pass through full
// extension and the actuated parametrization through a direct-kinematic
// singularity. Energy must stay constant.
TEST(Simulation, ShoulderCoastConservesEnergyWithEveryMethod) {
  const Scene s = test::scene("shoulder-coast");
  RunResult reference;
  for (Method method : {Method::Hocm, Method::Ictm, Method::Pcdm}) {
    const RunResult r = run<3>(s, method, Integrator::Rk4, 1e-3, true);
    const double rel = std::abs(r.energy_end - r.energy_start) / r.energy_start;
    EXPECT_LT(rel, 1e-8) << method_name(method);
    EXPECT_LT(r.closure_max, 1e-12) << method_name(method);
    EXPECT_GT(r.switches, 0) << "the coast crosses a singularity of the actuated joints";
    if (method == Method::Ictm) {
      // the run went close to the chain extensions (its fallbacks, if any, are
      // counted: test_loop_constraints checks the count at an exact extension)
      EXPECT_LT(r.worst_chain_rcond, 2e-2);
      std::printf("[ shoulder-coast ictm ] relative energy change %.3e, worst chain rcond %.3e, fallbacks %ld, "
                  "partition switches %ld\n", rel, r.worst_chain_rcond, r.fallbacks, r.switches);
    }
    if (method == Method::Hocm) reference = r;
    else EXPECT_LT(largest_deviation(r, reference), 1e-9) << method_name(method) << " vs hocm";
  }
}

// The paper's explicit Euler without projection: the loops drift open.
TEST(Simulation, ExplicitEulerWithoutProjectionDrifts) {
  const Scene s = test::scene("shoulder-coast");
  const RunResult r = run<3>(s, Method::Ictm, Integrator::Euler, 1e-3, false);
  const double rel = std::abs(r.energy_end - r.energy_start) / r.energy_start;
  std::printf("[ shoulder-coast euler, projection off ] largest closure gap %.3e m, relative energy change %.3e\n",
              r.closure_max, rel);
  EXPECT_GT(r.closure_max, 1e-6);
  EXPECT_LT(r.closure_max, 5e-2);
  EXPECT_GT(rel, 1e-5);
  EXPECT_LT(rel, 1.0);
  const RunResult p = run<3>(s, Method::Ictm, Integrator::Euler, 1e-3, true);
  EXPECT_LT(p.closure_max, 1e-12) << "projection closes the loops";
}

template <int N>
void check_tracking(const std::string& name) {
  const Scene s = test::scene(name);
  const RunResult h = run<N>(s, Method::Hocm, Integrator::Rk4, 1e-3, true);
  const double balance = h.energy_end - h.energy_start - h.work;
  std::printf("[ %s ] energy change %.6f J, actuator work %.6f J, balance error %.3e J\n", name.c_str(),
              h.energy_end - h.energy_start, h.work, balance);
  EXPECT_LT(std::abs(balance), 1e-5);
  for (Method method : {Method::Ictm, Method::Pcdm}) {
    const RunResult r = run<N>(s, method, Integrator::Rk4, 1e-3, true);
    EXPECT_LT(std::abs(r.energy_end - r.energy_start - r.work), 1e-5) << method_name(method);
    EXPECT_LT(largest_deviation(r, h), 1e-9) << method_name(method) << " vs hocm";
  }
}

TEST(Simulation, ShoulderTrackBalancesWorkAndEnergyAndMethodsAgree) { check_tracking<3>("shoulder-track"); }
TEST(Simulation, StewartTrackBalancesWorkAndEnergyAndMethodsAgree) { check_tracking<6>("stewart-track"); }

// Under zero-order hold the result converges to one trajectory as dt shrinks.
TEST(Simulation, StewartSwayConvergesWithTheTimeStep) {
  Scene s = test::scene("stewart-sway");
  s.duration = 1.0;
  const RunResult a = run<6>(s, Method::Ictm, Integrator::Rk4, 1e-3, true);
  const RunResult b = run<6>(s, Method::Ictm, Integrator::Rk4, 5e-4, true);
  const RunResult c = run<6>(s, Method::Ictm, Integrator::Rk4, 2.5e-4, true);
  const double ab = (a.platform.back() - b.platform.back()).norm();
  const double bc = (b.platform.back() - c.platform.back()).norm();
  std::printf("[ stewart-sway ] final platform difference dt 1e-3 vs 5e-4: %.3e m, 5e-4 vs 2.5e-4: %.3e m\n", ab, bc);
  EXPECT_LT(bc, ab / 8.0) << "fourth order: halving dt divides the difference by about 16";
  EXPECT_LT(ab, 1e-6);
}

TEST(Simulation, StepMustDivideTheControlPeriod) {
  Scene s = test::scene("stewart-track");
  s.solver.dt = 3e-4;
  EXPECT_THROW(Simulator<6> sim(s), InputError);
}

}  // namespace
}  // namespace loopsim
