// Closed-chain dynamics by virtual work (paper eqs 9-14): round trips,
// the inertia matrix, energy and statics.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "fixtures.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

constexpr double kRoundTrip = 1e-8;
constexpr double kStatics = 1e-6;

const Method kMethods[] = {Method::Hocm, Method::Ictm, Method::Pcdm};

template <int N>
void check_round_trip(const std::string& scene_name) {
  Simulator<N> sim(test::scene(scene_name));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    const JointVector<N> qd = test::random_vector<N>(rng, 1.0), qdd = test::random_vector<N>(rng, 3.0);
    for (Method method : kMethods) {
      ConstraintSettings s;
      s.method = method;
      const JointVector<N> tau = inverse_dynamics(m, d, s, g, phi, qd, qdd);
      forward_dynamics(m, d, s, g, phi, qd, tau);
      EXPECT_LT((d.qdd_a - qdd).cwiseAbs().maxCoeff(), kRoundTrip * std::max(1.0, qdd.norm()))
          << scene_name << " " << method_name(method) << " trial " << trial;
    }
  }
}

TEST(ClosedChainDynamics, InverseThenForwardRoundTripOnPlanarShoulder) { check_round_trip<3>(test::shoulder); }
TEST(ClosedChainDynamics, InverseThenForwardRoundTripOnStewartPlatform) { check_round_trip<6>(test::stewart); }

template <int N>
void check_inertia_and_energy(const std::string& scene_file) {
  const std::string& scene_name = scene_file;
  Simulator<N> sim(load_scene(scene_file));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    const JointVector<N> qd = test::random_vector<N>(rng, 1.0);
    ConstraintSettings s;
    kinematics(m, d, s, phi, qd);
    dynamics_terms(m, d, Eigen::Vector3d::Zero(), qd);
    const auto& I = d.I_aa;
    EXPECT_LT((I - I.transpose()).cwiseAbs().maxCoeff(), 1e-12 * I.cwiseAbs().maxCoeff());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(I);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "I_aa must be positive definite";
    Snapshot snap;
    fill_observables(m, d, Eigen::Vector3d::Zero(), snap);  // zero gravity: energy = kinetic
    const double ke = 0.5 * qd.dot(I * qd);
    EXPECT_NEAR(ke, snap.energy, 1e-12 * std::max(1.0, ke)) << scene_name << " trial " << trial;
  }
}

TEST(ClosedChainDynamics, InertiaIsSymmetricPositiveDefiniteAndGivesBodyEnergyOnPlanarShoulder) {
  check_inertia_and_energy<3>(test::scene_path(test::shoulder));
}
TEST(ClosedChainDynamics, InertiaIsSymmetricPositiveDefiniteAndGivesBodyEnergyOnStewartPlatform) {
  check_inertia_and_energy<6>(test::scene_path(test::stewart));
}
TEST(ClosedChainDynamics, InertiaIsSymmetricPositiveDefiniteAndGivesBodyEnergyOnOffCentreFullInertiaShoulder) {
  check_inertia_and_energy<3>(test::data_path("shoulder-offset-track"));
}
TEST(ClosedChainDynamics, InertiaIsSymmetricPositiveDefiniteAndGivesBodyEnergyOnOffCentreFullInertiaStewartPlatform) {
  check_inertia_and_energy<6>(test::data_path("stewart-offset-track"));
}

// The efforts that hold the mechanism at rest equal dV/dq_a along the
// loop-closure manifold (central differences of the potential energy).
template <int N>
void check_statics(const std::string& scene_file) {
  const std::string& scene_name = scene_file;
  Simulator<N> sim(load_scene(scene_file));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  const JointVector<N> zero = JointVector<N>::Zero();
  auto potential = [&](const PhiVector<N>& phi) {
    ConstraintSettings s;
    kinematics(m, d, s, phi, zero);
    Snapshot snap;
    fill_observables(m, d, g, snap);
    return snap.energy;
  };
  std::mt19937 rng(9);
  std::vector<PhiVector<N>> poses{sim.phi()};
  poses.push_back(test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08));
  poses.push_back(test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08));
  const double h = 1e-5;
  for (size_t p = 0; p < poses.size(); ++p) {
    ConstraintSettings s;
    const JointVector<N> tau = inverse_dynamics(m, d, s, g, poses[p], zero, zero);
    for (int i = 0; i < N; ++i) {
      PhiVector<N> plus = poses[p], minus = poses[p];
      plus[Model<N>::phi_index(i, m.chains[i].actuated)] += h;
      minus[Model<N>::phi_index(i, m.chains[i].actuated)] -= h;
      ASSERT_TRUE(project_to_closure(m, d, plus).converged);
      ASSERT_TRUE(project_to_closure(m, d, minus).converged);
      const double dV = (potential(plus) - potential(minus)) / (2 * h);
      EXPECT_NEAR(tau[i], dV, kStatics) << scene_name << " pose " << p << " actuator " << i;
    }
  }
}

// The actuator efforts that hold the mechanism (actuator_efforts of the
// inverse dynamics at rest) do not depend on the independent coordinates
// chosen: on partitions away from the actuated joints they still equal
// dV/dq_a along the closure manifold (the differences taken on the actuated
// partition, whose projection holds the actuated joints).
template <int N>
void check_holding_efforts_on_other_partitions(const std::string& scene_file) {
  Simulator<N> sim(load_scene(scene_file));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  const JointVector<N> zero = JointVector<N>::Zero();
  const std::array<int, N> actuated = d.indep;
  auto potential = [&](const PhiVector<N>& phi) {
    kinematics(m, d, ConstraintSettings{}, phi, zero);
    Snapshot snap;
    fill_observables(m, d, g, snap);
    return snap.energy;
  };
  std::mt19937 rng(11);
  const double h = 1e-5;
  for (int pose = 0; pose < 3; ++pose) {
    d.indep = actuated;
    const PhiVector<N> phi = pose == 0 ? sim.phi() : test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    JointVector<N> dV;
    for (int i = 0; i < N; ++i) {
      PhiVector<N> plus = phi, minus = phi;
      plus[Model<N>::phi_index(i, m.chains[i].actuated)] += h;
      minus[Model<N>::phi_index(i, m.chains[i].actuated)] -= h;
      ASSERT_TRUE(project_to_closure(m, d, plus).converged);
      ASSERT_TRUE(project_to_closure(m, d, minus).converged);
      dV[i] = (potential(plus) - potential(minus)) / (2 * h);
    }
    for (int shift = 1; shift < N; ++shift) {
      for (int r = 0; r < N; ++r) d.indep[r] = r % 2 ? actuated[r] : (actuated[r] + shift) % N;
      for (Method method : kMethods) {
        ConstraintSettings s;
        s.method = method;
        const JointVector<N> T = inverse_dynamics(m, d, s, g, phi, zero, zero);
        JointVector<N> tau;
        ASSERT_TRUE(actuator_efforts(m, d, T, tau)) << scene_file << " pose " << pose << " shift " << shift;
        EXPECT_LT((tau - dV).cwiseAbs().maxCoeff(), kStatics * std::max(1.0, dV.cwiseAbs().maxCoeff()))
            << scene_file << " pose " << pose << " shift " << shift << " " << method_name(method) << "\n"
            << tau.transpose() << "\n" << dV.transpose();
      }
    }
  }
}

TEST(ClosedChainDynamics, HoldingEffortsDoNotDependOnThePartitionOnPlanarShoulder) {
  check_holding_efforts_on_other_partitions<3>(test::scene_path(test::shoulder));
}
TEST(ClosedChainDynamics, HoldingEffortsDoNotDependOnThePartitionOnStewartPlatform) {
  check_holding_efforts_on_other_partitions<6>(test::scene_path(test::stewart));
}

// On the reference mechanisms and on their variants with the platform's
// centre of mass off its frame origin and full inertias (tests/data/).
TEST(ClosedChainDynamics, StaticEffortsEqualPotentialGradientOnPlanarShoulder) {
  check_statics<3>(test::scene_path(test::shoulder));
}
TEST(ClosedChainDynamics, StaticEffortsEqualPotentialGradientOnStewartPlatform) {
  check_statics<6>(test::scene_path(test::stewart));
}
TEST(ClosedChainDynamics, StaticEffortsEqualPotentialGradientOnOffCentreFullInertiaShoulder) {
  check_statics<3>(test::data_path("shoulder-offset-track"));
}
TEST(ClosedChainDynamics, StaticEffortsEqualPotentialGradientOnOffCentreFullInertiaStewartPlatform) {
  check_statics<6>(test::data_path("stewart-offset-track"));
}

// The motion does not depend on which joints are taken as independent: the
// joint accelerations of all joints agree (partition.hpp).
TEST(ClosedChainDynamics, JointAccelerationsDoNotDependOnTheIndependentJoints) {
  Simulator<3> sim(test::scene(test::shoulder));
  const Model<3>& m = sim.model();
  Data<3>& d = sim.data();
  const Eigen::Vector3d g = sim.scene().gravity;
  std::mt19937 rng(13);
  ConstraintSettings s;
  for (int trial = 0; trial < 10; ++trial) {
    const PhiVector<3> phi = test::random_closed_state(sim, rng, 0.3);
    const JointVector<3> qd = test::random_vector<3>(rng, 1.0), tau = test::random_vector<3>(rng, 2.0);
    auto all_accelerations = [&](const std::array<int, 3>& indep, const PhiVector<3>& phid_all) {
      d.indep = indep;
      JointVector<3> qdi;
      for (int r = 0; r < 3; ++r) qdi[r] = phid_all[r * 3 + indep[r]];
      forward_dynamics(m, d, s, g, phi, qdi, tau);
      const Eigen::Matrix<double, 6, 1> pdd = d.G_ap * d.qdd_a + d.Gd_p;
      PhiVector<3> out;
      int k = 0;  // d.passive_index(r, j), counted
      for (int r = 0; r < 3; ++r)
        for (int j = 0; j < 3; ++j) out[r * 3 + j] = j == indep[r] ? d.qdd_a[r] : pdd[k++];
      return std::make_pair(out, PhiVector<3>(d.phid));
    };
    d.indep = {0, 0, 0};
    kinematics(m, d, s, phi, qd);
    const PhiVector<3> phid = d.phid;
    const auto a = all_accelerations({0, 0, 0}, phid);
    const auto b = all_accelerations({1, 2, 1}, phid);
    EXPECT_LT((a.second - b.second).cwiseAbs().maxCoeff(), 1e-10) << "same velocities";
    EXPECT_LT((a.first - b.first).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, a.first.norm())) << "trial " << trial;
  }
}

}  // namespace
}  // namespace loopsim
