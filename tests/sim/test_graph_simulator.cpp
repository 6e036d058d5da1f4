// Stepping a graph mechanism (sim/step/graph_simulator.hpp): the four-bar of
// tests/data/graph-four-bar.json swinging under gravity keeps its energy to
// RK4's level and its loop closed at round-off; a held crank torque does the
// work that the energy gains.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "graph_ladder.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// The crank's rate as the one independent rate.
Eigen::VectorXd crank_rate(double w) {
  Eigen::VectorXd v(1);
  v << w;
  return v;
}

GraphSimulator four_bar(double dt) {
  Eigen::VectorXd q0(3);
  q0 << 1.0, -0.6, 1.6;  // crank 57 deg; coupler and rocker closed by the projection
  return GraphSimulator(load_graph_mechanism(test::data_path("graph-four-bar")), Eigen::Vector3d(0, -9.81, 0), dt,
                        q0);
}

TEST(GraphSimulator, TheFourBarCoastsWithItsEnergyAndItsLoopClosed) {
  GraphSimulator sim = four_bar(1e-3);
  ASSERT_EQ(sim.data().dof, 1);
  sim.set_independent_rates(crank_rate(4.0));  // crank 4 rad/s
  const double e0 = sim.energy();
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(3);
  double change = 0.0, ke_peak = 0.0, closure = 0.0, crank_travel = 0.0;
  double last = sim.q()[0];
  for (int k = 0; k < 2000; ++k) {
    sim.step(none);
    change = std::max(change, std::abs(sim.energy() - e0));
    ke_peak = std::max(ke_peak, sim.kinetic_energy());
    closure = std::max(closure, sim.closure());
    crank_travel += std::abs(sim.q()[0] - last);
    last = sim.q()[0];
  }
  const double drift = change / ke_peak;  // of the motion's energy, as the fast path's balance
  EXPECT_LT(drift, 1e-7) << "energy drift over 2 s at dt = 1 ms, of the largest kinetic energy " << ke_peak;
  EXPECT_LT(closure, 1e-12) << "largest closure residual, m";
  EXPECT_GT(crank_travel, 1.0) << "the mechanism moved";
  RecordProperty("energy_drift", sci(drift));
  RecordProperty("closure", sci(closure));
}

// A constant crank torque tau over a run: E(T) - E(0) = tau (q_crank(T) - q_crank(0)).
TEST(GraphSimulator, AHeldCrankTorqueDoesTheWorkTheEnergyGains) {
  GraphSimulator sim = four_bar(1e-3);
  const double e0 = sim.energy(), q0 = sim.q()[0];
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(3);
  tau[0] = 0.3;  // N m on the crank, the actuated joint
  double ke_peak = 0.0;
  for (int k = 0; k < 1000; ++k) {
    sim.step(tau);
    ke_peak = std::max(ke_peak, sim.kinetic_energy());
  }
  const double work = tau[0] * (sim.q()[0] - q0);
  EXPECT_GT(std::abs(work), 0.1) << "the torque did work";
  EXPECT_NEAR(sim.energy() - e0, work, 1e-7 * ke_peak) << "largest kinetic energy " << ke_peak;
  RecordProperty("work", sci(work));
  RecordProperty("balance_error", sci(sim.energy() - e0 - work));
}

// Halving the step cuts the error at t = 1 s by about 2^4 (RK4).
TEST(GraphSimulator, RK4ConvergesAtFourthOrder) {
  auto crank_at_one_second = [](double dt) {
    GraphSimulator sim = four_bar(dt);
    sim.set_independent_rates(crank_rate(4.0));
    const Eigen::VectorXd none = Eigen::VectorXd::Zero(3);
    const long n = std::lround(1.0 / dt);
    for (long k = 0; k < n; ++k) sim.step(none);
    return sim.q()[0];
  };
  const double a = crank_at_one_second(4e-3), b = crank_at_one_second(2e-3), c = crank_at_one_second(1e-3);
  const double ratio = std::abs(a - b) / std::abs(b - c);
  EXPECT_GT(ratio, 12.0) << a << " " << b << " " << c;
  EXPECT_LT(ratio, 20.0) << a << " " << b << " " << c;
}

// Rates from the left motor's alone on the five-bar (2 DOF): they match it,
// close the loop (A qd = 0), and have the least norm among all closed rates
// that match it, so they are orthogonal to the closed rates that keep the
// left motor still.
TEST(GraphSimulator, GivenRatesAreMatchedWithTheLeastNormClosedRates) {
  Eigen::VectorXd q0(4);
  q0 << 1.745, -0.6, 1.396, 0.6;
  GraphSimulator sim(load_graph_mechanism(std::string(LOOPSIM_ASSETS) + "/mechanisms/five_bar.json"),
                     Eigen::Vector3d(0, -9.81, 0), 1e-3, q0);
  ASSERT_EQ(sim.data().dof, 2);
  sim.set_joint_rates({{0, 1.5}});
  const Eigen::VectorXd qd = sim.rates();
  EXPECT_NEAR(qd[0], 1.5, 1e-12);
  const GraphData& d = sim.data();
  EXPECT_LT((d.A * qd).cwiseAbs().maxCoeff(), 1e-12) << "closed";
  // the closed rates with the left motor still: G z with (G z)_0 = 0
  const Eigen::MatrixXd& G = d.G;
  Eigen::Vector2d z(-G(0, 1), G(0, 0));
  const Eigen::VectorXd still = G * z;
  ASSERT_LT(std::abs(still[0]), 1e-12);
  ASSERT_GT(still.norm(), 1e-3);
  EXPECT_LT(std::abs(qd.dot(still)) / (qd.norm() * still.norm()), 1e-12) << "least norm: orthogonal to them";
  // every other matching closed rate is longer
  for (double t : {-0.3, 0.1, 0.4}) EXPECT_GT((qd + t * still).norm(), qd.norm());
}

// The ladder of k four-bar loops: k degrees of freedom by rank, its rectangles
// closed at home, and pushed sideways it sways with its energy and loops kept.
TEST(GraphSimulator, ALadderOfFourBarsHasOneFreedomPerLoopAndSwaysClosed) {
  for (int k : {1, 2, 4, 8}) {
    GraphSimulator sim(test::ladder(k), Eigen::Vector3d(0, -9.81, 0), 1e-3, test::ladder_home(k));
    EXPECT_EQ(sim.data().dof, k) << k << " loops";
    EXPECT_EQ(sim.data().redundant_rows.size(), static_cast<size_t>(3 * k)) << "the out-of-plane rows";
    EXPECT_LT(sim.closure(), 1e-13);
    std::vector<std::pair<int, double>> push;
    for (int i = 0; i < k; ++i) push.emplace_back(3 * i, i == 0 ? 0.5 : -0.2);  // the left columns' pins
    sim.set_joint_rates(push);
    const double e0 = sim.energy(), ke0 = sim.kinetic_energy();
    const Eigen::VectorXd none = Eigen::VectorXd::Zero(3 * k);
    double closure = 0.0, change = 0.0;
    for (int s = 0; s < 300; ++s) {
      sim.step(none);
      closure = std::max(closure, sim.closure());
      change = std::max(change, std::abs(sim.energy() - e0));
    }
    EXPECT_LT(closure, 1e-12) << k << " loops";
    EXPECT_LT(change, 1e-7 * std::max(ke0, 1e-3)) << k << " loops, kinetic energy at the start " << ke0;
  }
}

}  // namespace
}  // namespace loopsim
