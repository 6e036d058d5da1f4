// Actuation and integration on the general path: a redundantly actuated
// five-bar (three of its joints driven, 2 DOF) partitions with actuated
// independent joints; the effort distribution of the paper's 4.2 (eqs 56-59)
// makes the generalized forces of the PD law exactly, with the least
// weighted norm, so the motion is that of the undistributed efforts; rk45
// steps the general path to its tolerance and agrees with an independent
// reference: Lagrange multipliers in all joint coordinates, integrated by
// classical RK4 at a small step with the positions and rates projected onto
// the closure.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "fixtures.hpp"
#include "graph_lagrange.hpp"
#include "sim/algorithm/graph_effort_distribution.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

const Eigen::Vector3d kGravity(0.0, -9.81, 0.0);

GraphFile five_bar_file() { return load_graph_file(std::string(LOOPSIM_ASSETS) + "/mechanisms/five_bar.json"); }

int joint(const GraphMechanism& g, const std::string& name) {
  for (int j = 0; j < g.coordinates(); ++j)
    if (g.joints[j].name == name) return j;
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

// The five-bar with its left elbow driven too: 3 actuators, 2 DOF.
GraphFile redundant_five_bar() {
  GraphFile f = five_bar_file();
  f.mechanism.joints[joint(f.mechanism, "left.elbow")].actuated = true;
  return f;
}

GraphLaw pd_law(const GraphMechanism& g) {
  GraphLaw law;
  law.kind = GraphLaw::Kind::Pd;
  law.kp = 40.0;
  law.kd = 2.0;
  law.frequency = 0.7;
  const int n = g.coordinates();
  law.amplitude.setZero(n);
  law.phase.setZero(n);
  law.amplitude[joint(g, "left.motor")] = 0.4;
  law.amplitude[joint(g, "right.motor")] = 0.3;
  law.amplitude[joint(g, "left.elbow")] = -0.5;  // not consistent with the motors': the actuators would fight
  law.phase[joint(g, "right.motor")] = 1.0;
  return law;
}

TEST(GraphActuation, MoreActuatedJointsThanFreedomsPartitionWithActuatedIndependentOnes) {
  GraphFile f = redundant_five_bar();
  GraphSimulator sim(f.mechanism, kGravity, 1e-3, f.home);
  const GraphData& d = sim.data();
  ASSERT_EQ(d.dof, 2);
  ASSERT_EQ(d.indep.size(), 2u);
  for (int j : d.indep) EXPECT_TRUE(f.mechanism.joints[j].actuated) << f.mechanism.joints[j].name;
  int actuated_dependent = 0;
  for (int j : d.dep) actuated_dependent += f.mechanism.joints[j].actuated;
  EXPECT_EQ(actuated_dependent, 1) << "one of the three actuated joints follows the others";
  // G maps the independent rates onto closed rates
  const Eigen::MatrixXd& G = sim.rate_map();
  Eigen::MatrixXd AG(d.rows.size(), G.cols());
  for (size_t i = 0; i < d.rows.size(); ++i) AG.row(i) = d.A.row(d.rows[i]) * G;
  EXPECT_LT(AG.cwiseAbs().maxCoeff(), 1e-12);
}

// Weighted least norm: T_s - desired = W^-1 G_s lambda (the optimality
// condition of eqs 58-59) and G_s^T T_s = T_a (eq 57), against a direct
// solve of the equality-constrained least squares problem by its KKT system.
TEST(GraphActuation, DistributedEffortsMakeTheGeneralizedForcesWithTheLeastWeightedNorm) {
  GraphFile f = redundant_five_bar();
  GraphSimulator sim(f.mechanism, kGravity, 1e-3, f.home);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GraphActuation act;
  for (int j = 0; j < f.mechanism.coordinates(); ++j)
    if (f.mechanism.joints[j].actuated) act.joints.push_back(j);
  const int ns = static_cast<int>(act.joints.size());
  act.weight = Eigen::Vector3d(1.0, 4.0, 0.25);
  act.desired = Eigen::Vector3d(0.5, -1.0, 2.0);
  GraphDistributionWork work;
  for (int trial = 0; trial < 8; ++trial) {
    sim.set_independent_rates(Eigen::Vector2d(u(rng), u(rng)));
    sim.step(Eigen::VectorXd::Zero(f.mechanism.coordinates()));
    const Eigen::MatrixXd& G = sim.rate_map();
    const Eigen::VectorXd T_a = Eigen::Vector2d(3.0 * u(rng), 3.0 * u(rng));
    Eigen::VectorXd T_s;
    ASSERT_GT(graph_distribute_efforts(sim.data(), act, T_a, T_s, work), 0.0);
    Eigen::MatrixXd G_s(ns, 2);
    for (int i = 0; i < ns; ++i) G_s.row(i) = G.row(act.joints[i]);
    EXPECT_LT((G_s.transpose() * T_s - T_a).cwiseAbs().maxCoeff(), 1e-12) << "eq 57";
    // min (T - T_n)^T W (T - T_n) s.t. G_s^T T = T_a: [W G_s; G_s^T 0] [T; -mu] = [W T_n; T_a]
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(ns + 2, ns + 2);
    K.topLeftCorner(ns, ns) = act.weight.asDiagonal();
    K.topRightCorner(ns, 2) = G_s;
    K.bottomLeftCorner(2, ns) = G_s.transpose();
    Eigen::VectorXd rhs(ns + 2);
    rhs << act.weight.cwiseProduct(act.desired), T_a;
    const Eigen::VectorXd best = K.fullPivLu().solve(rhs).head(ns);
    EXPECT_LT((T_s - best).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial << ": " << T_s.transpose() << " vs "
                                                          << best.transpose();
  }
}

// The PD law's efforts on three actuators of a 2-DOF mechanism fight each
// other (the elbow's reference does not follow the motors'); distributed,
// they make the same generalized forces at every control instant, so the
// motion is the same up to the zero-order hold (the joint efforts are held
// over a step, the pose and with it G move): the difference of the two runs
// halves with dt, while the distributed efforts stay the smaller (the least
// norm of all that make those forces).
struct DistributedAgainstRaw {
  double difference = 0.0, raw_norm = 0.0, distributed_norm = 0.0, moved = 0.0;
};

DistributedAgainstRaw distributed_against_raw(double dt) {
  GraphFile f = redundant_five_bar();
  const GraphMechanism& g = f.mechanism;
  GraphSimulator distributed(g, Eigen::Vector3d::Zero(), dt, f.home), raw(g, Eigen::Vector3d::Zero(), dt, f.home);
  GraphEfforts law(g, pd_law(g), distributed.q(), distributed.data().dof);
  EXPECT_TRUE(law.distributes());
  DistributedAgainstRaw out;
  const Eigen::VectorXd q0 = raw.q();
  const GraphLaw pd = pd_law(g);
  const long steps = std::lround(0.4 / dt);
  for (long k = 0; k < steps; ++k) {
    const Eigen::VectorXd tau = law.evaluate(distributed);
    const Eigen::MatrixXd& G = raw.rate_map();  // the undistributed PD efforts at the raw run's state
    Eigen::VectorXd tau_raw = Eigen::VectorXd::Zero(g.coordinates());
    for (int j : law.actuated()) {
      const double r = q0[j] + pd.amplitude[j] * std::sin(2 * M_PI * pd.frequency * raw.time() + pd.phase[j]);
      tau_raw[j] = pd.kp * (r - raw.q()[j]) - pd.kd * G.row(j).dot(raw.qd_a());
    }
    out.raw_norm = std::max(out.raw_norm, tau_raw.norm());
    out.distributed_norm = std::max(out.distributed_norm, tau.norm());
    distributed.step(tau);
    raw.step(tau_raw);
    out.difference = std::max(out.difference, (distributed.q() - raw.q()).cwiseAbs().maxCoeff());
    out.moved = std::max(out.moved, (raw.q() - q0).cwiseAbs().maxCoeff());
  }
  return out;
}

TEST(GraphActuation, DistributionChangesTheEffortsNotTheMotion) {
  const DistributedAgainstRaw coarse = distributed_against_raw(1e-3), fine = distributed_against_raw(5e-4);
  EXPECT_GT(coarse.moved, 0.1) << "rad: the law moved the mechanism";
  EXPECT_LT(coarse.difference, 1e-3 * coarse.moved) << "rad";
  EXPECT_GT(coarse.difference / fine.difference, 1.8) << coarse.difference << " " << fine.difference;
  EXPECT_LT(coarse.distributed_norm, coarse.raw_norm) << "the distributed efforts are the smaller";
  std::printf("five-bar, 3 actuators, 0.4 s: runs differ by %.3g rad at 1 ms, %.3g at 0.5 ms; largest |tau| %.4g raw, "
              "%.4g distributed\n", coarse.difference, fine.difference, coarse.raw_norm, coarse.distributed_norm);
}

// A weak actuator (weight 100) is loaded less than with equal weights.
TEST(GraphActuation, AHeavierWeightLoadsItsActuatorLess) {
  GraphFile f = redundant_five_bar();
  const GraphMechanism& g = f.mechanism;
  auto peak_elbow = [&](double elbow_weight) {
    GraphSimulator sim(g, Eigen::Vector3d::Zero(), 1e-3, f.home);
    GraphLaw pd = pd_law(g);
    pd.weight.setZero(g.coordinates());
    pd.weight[joint(g, "left.elbow")] = elbow_weight;
    GraphEfforts law(g, pd, sim.q(), sim.data().dof);
    double peak = 0.0;
    for (int k = 0; k < 300; ++k) {
      const Eigen::VectorXd tau = law.evaluate(sim);
      peak = std::max(peak, std::abs(tau[joint(g, "left.elbow")]));
      sim.step(tau);
    }
    return peak;
  };
  EXPECT_LT(peak_elbow(100.0), 0.5 * peak_elbow(1.0));
}

// The five-bar swinging through its stretched pose under gravity for 1 s:
// the general path at rk45 tol 1e-12 and the reference agree to 1e-8 rad
// in every joint coordinate (the closure makes that metres at the links'
// lengths of 0.25-0.3 m).
TEST(GraphActuation, Rk45AgreesWithLagrangeMultipliersInAllCoordinates) {
  GraphFile f = five_bar_file();
  GraphSimulator sim(f.mechanism, kGravity, 1e-3, f.home);
  sim.use_rk45(1e-12);
  sim.set_joint_rates({{joint(f.mechanism, "left.motor"), 1.0}, {joint(f.mechanism, "right.motor"), -1.0}});
  test::LagrangeReference ref{f.mechanism, make_graph_data(f.mechanism), kGravity, sim.q(), sim.rates()};
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(f.mechanism.coordinates());
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    sim.step(none);
    for (int s = 0; s < 10; ++s) ref.step(1e-4);
    worst = std::max(worst, (sim.q() - ref.q).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-8) << "rad";
  EXPECT_GT(sim.partition_switches(), 0) << "it passed the stretched pose";
  EXPECT_GT(sim.rk45_accepted(), 1000);
  std::printf("five-bar 1 s: rk45 1e-12 vs Lagrange multipliers (RK4 0.1 ms, projected): %.3g rad, %ld steps\n", worst,
              sim.rk45_accepted());
}

// Coasting without gravity, rk45 at tol 1e-10 keeps the energy far below
// rk4's 1 ms level.
TEST(GraphActuation, Rk45KeepsTheEnergyToItsTolerance) {
  GraphFile f = five_bar_file();
  auto drift = [&](bool rk45) {
    GraphSimulator sim(f.mechanism, Eigen::Vector3d::Zero(), 1e-3, f.home);
    if (rk45) sim.use_rk45(1e-10);
    sim.set_joint_rates({{joint(f.mechanism, "left.motor"), 2.0}, {joint(f.mechanism, "right.motor"), -1.0}});
    const double e0 = sim.energy();
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      sim.step(Eigen::VectorXd::Zero(f.mechanism.coordinates()));
      worst = std::max(worst, std::abs(sim.energy() - e0));
    }
    return worst / e0;  // gravity off: all of it kinetic
  };
  const double d45 = drift(true), d4 = drift(false);
  EXPECT_LT(d45, 1e-9);
  EXPECT_LT(d45, 0.1 * d4);
  std::printf("five-bar coasting 1 s: energy drift rk45 1e-10 %.3g, rk4 1 ms %.3g\n", d45, d4);
}

}  // namespace
}  // namespace loopsim
