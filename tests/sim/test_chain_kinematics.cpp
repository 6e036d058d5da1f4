// Each chain's Jacobian [rG_phi^u] (eq 2) and H (eq 3) against central finite
// differences of its own forward kinematics, at random configurations.
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace loopsim {
namespace {

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-7;

// Task twist between two nearby poses, per unit parameter: the central difference of u.
template <int N>
Eigen::Matrix<double, N, 1> pose_difference(const ChainFrames<double, N>& a, const ChainFrames<double, N>& b, double h) {
  return closure_residual<double, N>(a, b) / h;
}

template <int N>
void check_chain_derivatives(const std::string& scene_name) {
  Simulator<N> sim(test::scene(scene_name));
  const Model<N>& m = sim.model();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int trial = 0; trial < 20; ++trial) {
    for (int r = 0; r < N; ++r) {
      const ChainModel<N>& c = m.chains[r];
      JointVector<N> q = sim.phi().template segment<N>(r * N);
      for (int j = 0; j < N; ++j) q[j] += u(rng);
      const JointVector<N> qd = test::random_vector<N>(rng, 1.0);
      ChainFrames<double, N> f, fp, fm;
      ChainMotion<double, N> mo;
      Eigen::Matrix<double, N, N> J, Jp, Jm;
      Eigen::Matrix<double, N, 1> H;
      chain_frames<double, N>(c, q, f);
      chain_jacobian(c, f, mo, J);
      chain_velocity(f, qd, mo, H);
      for (int j = 0; j < N; ++j) {
        JointVector<N> qp = q, qm = q;
        qp[j] += kStep;
        qm[j] -= kStep;
        chain_frames<double, N>(c, qp, fp);
        chain_frames<double, N>(c, qm, fm);
        const Eigen::Matrix<double, N, 1> col = pose_difference(fp, fm, 2 * kStep);
        EXPECT_LT((col - J.col(j)).cwiseAbs().maxCoeff(), kTolerance) << scene_name << " chain " << r << " joint " << j;
      }
      // H = d/dt([rG_phi^u] qd) along q(t) = q + qd t, i.e. u_ddot at q_ddot = 0.
      chain_frames<double, N>(c, JointVector<N>(q + kStep * qd), fp);
      chain_frames<double, N>(c, JointVector<N>(q - kStep * qd), fm);
      ChainMotion<double, N> mp, mm;
      chain_jacobian(c, fp, mp, Jp);
      chain_jacobian(c, fm, mm, Jm);
      const Eigen::Matrix<double, N, 1> H_fd = (Jp * qd - Jm * qd) / (2 * kStep);
      EXPECT_LT((H_fd - H).cwiseAbs().maxCoeff(), kTolerance * std::max(1.0, H.norm())) << scene_name << " chain " << r;
    }
  }
}

TEST(ChainKinematics, JacobianAndHMatchFiniteDifferencesOnPlanarShoulder) { check_chain_derivatives<3>(test::shoulder); }
TEST(ChainKinematics, JacobianAndHMatchFiniteDifferencesOnStewartPlatform) { check_chain_derivatives<6>(test::stewart); }

TEST(ChainKinematics, ChainFramesAreRigidRotations) {
  Simulator<6> sim(test::scene(test::stewart));
  for (int r = 0; r < 6; ++r) {
    ChainFrames<double, 6> f;
    chain_frames<double, 6>(sim.model().chains[r], sim.phi().segment<6>(r * 6), f);
    EXPECT_LT((f.R_P * f.R_P.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(f.R_P.determinant(), 1.0, 1e-14);
  }
}

}  // namespace
}  // namespace loopsim
