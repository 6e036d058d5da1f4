// The external wrench on the platform (sim/algorithm/platform_wrench.hpp): statics by
// virtual work through the loop-closure solve (not through G), and the energy
// balance of a run that it works on.
#include <gtest/gtest.h>

#include <random>

#include "fixtures.hpp"
#include "sim/step/simulation.hpp"

using namespace loopsim;

namespace {

template <int N>
PlatformWrench test_wrench() {
  PlatformWrench w;
  if (N == 3) {
    w.force = Eigen::Vector3d(5.0, -3.0, 0.0);  // in the plane of the shoulder
    w.point = Eigen::Vector3d(0.05, 0.02, 0.0);
  } else {
    w.force = Eigen::Vector3d(30.0, -20.0, 50.0);
    w.point = Eigen::Vector3d(0.1, 0.05, 0.02);
  }
  return w;
}

// The efforts that hold the mechanism at rest against the wrench (no
// gravity) do the opposite virtual work: tau_i = -f . dx/dq_i, with x the
// point of application and dx/dq_i by central differences of the closed
// mechanism moved along q_i by its own Newton solve.
template <int N>
void check_statics(const std::string& name) {
  Scene sc = test::scene(name);
  sc.gravity.setZero();
  Simulator<N> sim(sc);
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  const PlatformWrench w = test_wrench<N>();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    ConstraintSettings s;
    const JointVector<N> zero = JointVector<N>::Zero();
    const JointVector<N> tau = inverse_dynamics(m, d, s, sc.gravity, phi, zero, zero, &w);
    const double h = 1e-6;
    for (int i = 0; i < N; ++i) {
      Eigen::Vector3d x[2];
      for (int side = 0; side < 2; ++side) {
        PhiVector<N> p = phi;
        p[Model<N>::phi_index(i, m.chains[i].actuated)] += side == 0 ? h : -h;
        ASSERT_TRUE(project_to_closure(m, d, p).converged);
        open_chain_positions(m, d, p);
        x[side] = wrench_point(d, w);
      }
      const double virtual_work = w.force.dot(x[0] - x[1]) / (2 * h);
      EXPECT_NEAR(tau[i], -virtual_work, 1e-6 * (1.0 + std::abs(tau[i]))) << name << " joint " << i;
    }
    // and forward dynamics with those efforts keeps it at rest
    forward_dynamics(m, d, s, sc.gravity, phi, zero, tau, &w);
    EXPECT_LT(d.qdd_a.cwiseAbs().maxCoeff(), 1e-8) << name;
  }
}

template <int N>
void check_energy(const std::string& name) {
  Scene sc = test::scene(name);
  sc.duration = 1.0;
  std::unique_ptr<Simulation> plain = make_simulation(sc), pushed = make_simulation(sc);
  pushed->set_platform_wrench(test_wrench<N>());
  Snapshot a, b;
  pushed->observe(b);
  const double e0 = b.energy;
  for (int k = 0; k < 1000; ++k) {
    plain->step();
    pushed->step();
  }
  plain->observe(a);
  pushed->observe(b);
  EXPECT_GT((a.bodies[0].x - b.bodies[0].x).norm(), 1e-5) << name << ": the wrench moves the platform";
  EXPECT_GT(std::abs(b.work - a.work), 1e-3) << name << ": and works on it";
  // E(T) - E(0) = work of the actuators and of the wrench, to rk4's level
  EXPECT_LT(std::abs(b.energy - e0 - b.work), 1e-6) << name;
  EXPECT_LT(pushed->defect_worst(), 1e-6) << name;
}

}  // namespace

TEST(PlatformWrench, StaticsByVirtualWorkOnPlanarShoulder) { check_statics<3>("shoulder-track"); }
TEST(PlatformWrench, StaticsByVirtualWorkOnStewartPlatform) { check_statics<6>("stewart-track"); }
TEST(PlatformWrench, EnergyBalanceIncludesItsWorkOnPlanarShoulder) { check_energy<3>("shoulder-track"); }
TEST(PlatformWrench, EnergyBalanceIncludesItsWorkOnStewartPlatform) { check_energy<6>("stewart-track"); }
