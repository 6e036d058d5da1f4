// chain_inverse.hpp: the block inverse of a chain Jacobian that ends in a
// spherical joint against SmallLU's Gauss-Jordan, and where each is used.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

constexpr double kAgreement = 1e-14;  // relative to |J^-1|, both exact to round-off

TEST(ChainInverse, WristDetectedFromTheMechanismData) {
  Simulator<6> stewart(test::scene(test::stewart));
  for (const ChainModel<6>& c : stewart.model().chains) EXPECT_EQ(c.wrist, 3);  // s1, s2, s3
  Simulator<3> shoulder(test::scene(test::shoulder));
  for (const ChainModel<3>& c : shoulder.model().chains) EXPECT_EQ(c.wrist, -1);
  // An offset between the wrist's joints breaks the common point.
  MechanismDesc desc = stewart.scene().mechanism;
  desc.chains[2].joints[4].origin.p = Eigen::Vector3d(0.0, 0.0, 0.01);
  const Model<6> m = build_model<6>(desc);
  EXPECT_EQ(m.chains[2].wrist, -1);
  EXPECT_EQ(m.chains[1].wrist, 3);
}

TEST(ChainInverse, BlockInverseMatchesSmallLuOnStewartLegs) {
  for (const char* name : {"stewart-track"}) {
    Simulator<6> sim(test::scene(name));
    std::mt19937 rng(7);
    double worst = 0.0, worst_rc = 0.0;
    for (int trial = 0; trial < 20; ++trial) {
      const PhiVector<6> phi = test::random_closed_state(sim, rng, 0.15);
      Data<6>& d = sim.data();
      open_chain_positions(sim.model(), d, phi);
      for (int r = 0; r < 6; ++r) {
        Eigen::Matrix<double, 6, 6> block, lu;
        const double rc_block = chain_jacobian_inverse(sim.model().chains[r], d.frames[r], d.J[r], block);
        const double rc_lu = SmallLU<double, 6>::invert(d.J[r], lu);
        ASSERT_GT(rc_block, 0.0);
        worst = std::max(worst, (block - lu).cwiseAbs().maxCoeff() / lu.cwiseAbs().maxCoeff());
        worst_rc = std::max(worst_rc, std::abs(rc_block - rc_lu) / rc_lu);
        EXPECT_LT(((block * d.J[r]) - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), 1e-13);
      }
    }
    EXPECT_LT(worst, kAgreement) << name;
    EXPECT_LT(worst_rc, 1e-12) << name;
  }
}

TEST(ChainInverse, BlockInverseMatchesSmallLuOnOffCentreVariant) {
  Simulator<6> sim(load_scene(test::data_path("stewart-offset-track")));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const PhiVector<6> phi = test::random_closed_state(sim, rng, 0.1);
    Data<6>& d = sim.data();
    open_chain_positions(sim.model(), d, phi);
    for (int r = 0; r < 6; ++r) {
      Eigen::Matrix<double, 6, 6> block, lu;
      ASSERT_GE(sim.model().chains[r].wrist, 0);
      chain_jacobian_inverse(sim.model().chains[r], d.frames[r], d.J[r], block);
      SmallLU<double, 6>::invert(d.J[r], lu);
      EXPECT_LT((block - lu).cwiseAbs().maxCoeff() / lu.cwiseAbs().maxCoeff(), kAgreement);
    }
  }
}

// A wrist whose three axes lie in one plane: the Jacobian is singular, and
// the block inverse says so (0) as the LU does.
TEST(ChainInverse, SingularWristReturnsZero) {
  Simulator<6> sim(test::scene(test::stewart));
  Data<6>& d = sim.data();
  PhiVector<6> phi = sim.phi();
  phi[Model<6>::phi_index(0, 4)] = M_PI / 2;  // s2 at 90 degrees: s1 and s3 aligned
  open_chain_positions(sim.model(), d, phi);
  Eigen::Matrix<double, 6, 6> block, lu;
  const double rc_block = chain_jacobian_inverse(sim.model().chains[0], d.frames[0], d.J[0], block);
  const double rc_lu = SmallLU<double, 6>::invert(d.J[0], lu);
  EXPECT_LT(rc_block, 1e-12);
  EXPECT_LT(rc_lu, 1e-12);
}

// ICTM through the block inverse gives the loop constraints that HOCM's
// dense LU gives.
TEST(ChainInverse, IctmWithBlocksMatchesHocm) {
  Simulator<6> sim(test::scene(test::stewart));
  std::mt19937 rng(3);
  const PhiVector<6> phi = test::random_closed_state(sim, rng, 0.1);
  const JointVector<6> qd = test::random_vector<6>(rng, 0.5);
  Data<6>& d = sim.data();
  ConstraintSettings s;
  s.method = Method::Hocm;
  kinematics(sim.model(), d, s, phi, qd);
  const auto G_hocm = d.G_ap;
  const auto Gd_hocm = d.Gd_p;
  s.method = Method::Ictm;
  kinematics(sim.model(), d, s, phi, qd);
  ASSERT_FALSE(d.fell_back);
  EXPECT_LT((d.G_ap - G_hocm).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((d.Gd_p - Gd_hocm).cwiseAbs().maxCoeff(), 1e-11);
}

}  // namespace
}  // namespace loopsim
