// Torque distribution for redundant actuation (paper section 4.2, eqs 56-59):
// the driven efforts do the virtual work of T_a on displacements that keep the
// loops closed (finite differences through the loop-closure solve), they are
// the weighted least-squares optimum, and without redundancy they are the
// unique efforts that the forward dynamics turns back into the accelerations.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "sim/algorithm/torque_distribution.hpp"

namespace loopsim {
namespace {

// Every chain's actuated joint plus `extra` joints of each chain after it.
template <int N>
RedundantActuation<N> driven_set(const Model<N>& m, int extra, std::mt19937& rng) {
  RedundantActuation<N> ra;
  for (int r = 0; r < N; ++r) {
    const int k = m.chains[r].actuated;
    ra.joints.push_back(Model<N>::phi_index(r, k));
    for (int e = 1; e <= extra; ++e) ra.joints.push_back(Model<N>::phi_index(r, (k + e) % N));
  }
  const int ns = static_cast<int>(ra.joints.size());
  std::uniform_real_distribution<double> w(0.5, 4.0), t(-2.0, 2.0);
  ra.weight.resize(ns);
  ra.desired.resize(ns);
  for (int i = 0; i < ns; ++i) {
    ra.weight[i] = w(rng);
    ra.desired[i] = t(rng);
  }
  return ra;
}

template <int N>
void check_distribution(const std::string& scene_name) {
  Simulator<N> sim(test::scene(scene_name));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  ConstraintSettings cs;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    const JointVector<N> qd = test::random_vector<N>(rng, 1.0), qdd = test::random_vector<N>(rng, 3.0);
    const JointVector<N> T_a = inverse_dynamics(m, d, cs, g, phi, qd, qdd);
    const RedundantActuation<N> ra = driven_set(m, 1, rng);
    check_redundant_actuation(ra, "test");
    DrivenVector<N> T_s;
    ASSERT_GT(distribute_torques(d, ra, T_a, T_s), 0.0);
    const int ns = static_cast<int>(ra.joints.size());
    ASSERT_EQ(T_s.size(), ns);

    // eq 57: [G_a^s]^T T_s = T_a
    Eigen::Matrix<double, Eigen::Dynamic, N> G(ns, N);
    for (int i = 0; i < ns; ++i) G.row(i) = rate_map_row(d, ra.joints[i]);
    EXPECT_LT((G.transpose() * T_s - T_a).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, T_a.norm()));

    // eq 56 against the mechanism itself: a displacement of the independent
    // coordinates with the loops closed again (central differences through
    // project_to_closure, not through G) takes the same virtual work
    const JointVector<N> da = test::random_vector<N>(rng, 1.0);
    const double eps = 1e-6;
    auto displaced = [&](double h) {
      PhiVector<N> p = phi;
      for (int r = 0; r < N; ++r) p[Model<N>::phi_index(r, m.chains[r].actuated)] += h * da[r];
      EXPECT_TRUE(project_to_closure(m, d, p).converged);
      return p;
    };
    const PhiVector<N> dphi = (displaced(eps) - displaced(-eps)) / (2 * eps);
    double work_s = 0.0;
    for (int i = 0; i < ns; ++i) work_s += T_s[i] * dphi[ra.joints[i]];
    EXPECT_NEAR(work_s, T_a.dot(da), 1e-6 * std::max(1.0, T_s.norm() * dphi.norm())) << scene_name << " trial " << trial;

    // eqs 58-59 minimise (T_s - T_n)^T W (T_s - T_n) on eq 57: W (T_s - T_n)
    // lies in the range of [G_a^s] (Lagrange), and moving along the null space
    // of [G_a^s]^T only costs more
    const DrivenVector<N> r = ra.weight.cwiseProduct(T_s - ra.desired);
    const JointVector<N> lambda = (G.transpose() * G).ldlt().solve(G.transpose() * r);
    EXPECT_LT((G * lambda - r).norm(), 1e-9 * std::max(1.0, r.norm()));
    const Eigen::MatrixXd Gt = G.transpose();
    const Eigen::MatrixXd null = Gt.fullPivLu().kernel();
    ASSERT_EQ(null.cols(), ns - N);
    auto cost = [&](const Eigen::VectorXd& t) { return (t - ra.desired).dot(ra.weight.cwiseProduct(t - ra.desired)); };
    for (int c = 0; c < null.cols(); ++c) {
      EXPECT_GT(cost(T_s + 0.01 * null.col(c)), cost(T_s));
      EXPECT_GT(cost(T_s - 0.01 * null.col(c)), cost(T_s));
    }
  }
}

TEST(TorqueDistribution, RedundantEffortsDoTheWorkOfTaOnPlanarShoulder) { check_distribution<3>(test::shoulder); }
TEST(TorqueDistribution, RedundantEffortsDoTheWorkOfTaOnStewartPlatform) { check_distribution<6>(test::stewart); }

// Without redundancy (s = the actuated joints) the solution is unique: the
// efforts the forward dynamics turns back into the prescribed accelerations.
TEST(TorqueDistribution, NonRedundantSetGivesTheUniqueEffortsOfTheForwardDynamics) {
  Simulator<6> sim(test::scene(test::stewart));
  const Model<6>& m = sim.model();
  Data<6>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  ConstraintSettings cs;
  std::mt19937 rng(5);
  const PhiVector<6> phi = test::random_closed_state(sim, rng, 0.08);
  const JointVector<6> qd = test::random_vector<6>(rng, 1.0), qdd = test::random_vector<6>(rng, 3.0);
  const JointVector<6> T_a = inverse_dynamics(m, d, cs, g, phi, qd, qdd);
  const RedundantActuation<6> ra = driven_set(m, 0, rng);
  DrivenVector<6> T_s;
  ASSERT_GT(distribute_torques(d, ra, T_a, T_s), 0.0);
  forward_dynamics(m, d, cs, g, phi, qd, JointVector<6>(T_s));
  EXPECT_LT((d.qdd_a - qdd).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, qdd.norm()));
}

TEST(TorqueDistribution, DrivenSetsThatCannotWorkAreRejected) {
  Simulator<3> sim(test::scene(test::shoulder));
  const Model<3>& m = sim.model();
  Data<3>& d = sim.data();
  std::mt19937 rng(2);
  RedundantActuation<3> ra = driven_set(m, 1, rng);
  ra.joints[1] = ra.joints[0];
  EXPECT_THROW(check_redundant_actuation(ra, "driven"), InputError);
  ra = driven_set(m, 1, rng);
  ra.weight[2] = 0.0;
  EXPECT_THROW(check_redundant_actuation(ra, "driven"), InputError);
  ra = driven_set(m, 0, rng);
  ra.joints.pop_back();
  ra.weight.conservativeResize(2);
  ra.desired.conservativeResize(2);
  EXPECT_THROW(check_redundant_actuation(ra, "driven"), InputError) << "fewer joints than freedoms";
  // three joints of one chain can drive the platform's three freedoms (no
  // redundancy, a valid set away from that chain's singularities)
  ConstraintSettings cs;
  kinematics(m, d, cs, sim.phi(), JointVector<3>(JointVector<3>::Zero()));
  RedundantActuation<3> one_chain;
  one_chain.joints = {Model<3>::phi_index(0, 0), Model<3>::phi_index(0, 1), Model<3>::phi_index(0, 2)};
  one_chain.weight = DrivenVector<3>::Ones(3);
  one_chain.desired = DrivenVector<3>::Zero(3);
  check_redundant_actuation(one_chain, "one chain");
  DrivenVector<3> T_s;
  EXPECT_GT(distribute_torques(d, one_chain, JointVector<3>(1.0, -2.0, 0.5), T_s), 0.0);
  // with the dependent joints' rate map zero (a degenerate stand-in state) the
  // passive joints alone can do no work on T_a: rejected, not divided by zero
  d.G_ap.setZero();
  RedundantActuation<3> passive_only;
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < 3; ++j)
      if (j != d.indep[r]) passive_only.joints.push_back(Model<3>::phi_index(r, j));
  passive_only.weight = DrivenVector<3>::Ones(6);
  passive_only.desired = DrivenVector<3>::Zero(6);
  EXPECT_EQ(distribute_torques(d, passive_only, JointVector<3>(1.0, 0.0, 0.0), T_s), 0.0);
}

}  // namespace
}  // namespace loopsim
