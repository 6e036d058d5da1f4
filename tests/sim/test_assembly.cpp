// Assembly (sim/algorithm/assembly.hpp): a mechanism written without seeds
// assembles into the branch its ranges declare; a refusal says what failed:
// a pose out of the chain's reach, no solution within the ranges, or no
// start that converged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fixtures.hpp"

namespace loopsim {
namespace {

MechanismDesc without_seeds(MechanismDesc m) {
  for (ChainDesc& c : m.chains)
    for (JointDesc& j : c.joints) j.seed = 0.0;
  return m;
}

template <int N>
void expect_same_home_without_seeds(const char* scene_name) {
  Scene s = test::scene(scene_name);
  Simulator<N> seeded(s);
  s.mechanism = without_seeds(s.mechanism);
  Simulator<N> zero(s);
  // the same branch (the ranges pick it), the loops closed at round-off
  EXPECT_LT((zero.phi() - seeded.phi()).cwiseAbs().maxCoeff(), 1e-9) << scene_name;
  EXPECT_EQ(zero.data().indep, seeded.data().indep);
}

TEST(Assembly, PlanarShoulderWithZeroSeedsAssemblesOnItsDeclaredBranch) {
  expect_same_home_without_seeds<3>("shoulder-track");
}
TEST(Assembly, StewartPlatformWithZeroSeedsAssembles) { expect_same_home_without_seeds<6>("stewart-track"); }
// the sliders' strokes (a rail's first joint, a leg's middle one) pick the branch
TEST(Assembly, HexapodWithZeroSeedsAssembles) { expect_same_home_without_seeds<6>("hexapod-track"); }
TEST(Assembly, PlanarRprWithZeroSeedsAssembles) { expect_same_home_without_seeds<3>("rpr-track"); }

// Without the ranges that pick a branch the zero seeds still assemble: to
// some branch, closed.
TEST(Assembly, ZeroSeedsWithoutBranchesStillClose) {
  Scene s = test::scene("shoulder-track");
  s.mechanism = without_seeds(s.mechanism);
  for (ChainDesc& c : s.mechanism.chains)
    for (JointDesc& j : c.joints) j.lower = -1e300, j.upper = 1e300;
  Simulator<3> sim(s);
  PhiVector<3> phi = sim.phi();
  EXPECT_TRUE(project_to_closure(sim.model(), sim.data(), phi).converged);
  EXPECT_LT((phi - sim.phi()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Assembly, APoseOutOfReachSaysHowFarAndHowLong) {
  Scene s = test::scene("shoulder-track");  // links of fixed length
  s.initial.home = false;
  s.initial.pose.p = Eigen::Vector3d(5.0, 0, 0);
  try {
    Simulator<3> sim(s);
    FAIL() << "a pose 5 m away is out of reach";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("initial.pose': unreachable: chain 'leg0'"), std::string::npos) << m;
    // measured from the chain's first joint to its last link's origin on the platform
    Simulator<3> home(test::scene("shoulder-track"));
    const ChainModel<3>& c = home.model().chains[0];
    char needs[64], reach[64];
    std::snprintf(needs, sizeof needs, "needs %.3g m", (s.initial.pose.p + c.attach_P - c.joints[0].t0).head<2>().norm());
    std::snprintf(reach, sizeof reach, "has at most %.3g m", c.joints[1].t0.norm() + c.joints[2].t0.norm());
    EXPECT_NE(m.find(needs), std::string::npos) << needs << " in " << m;
    EXPECT_NE(m.find(reach), std::string::npos) << reach << " in " << m;
  }
}

// A branch declared a whole turn away ([pi, 2 pi] for the elbows' [-pi, 0]):
// the same configuration, its elbow angles a turn up.
TEST(Assembly, ARangeAWholeTurnAwayIsReachedByTurning) {
  Scene s = test::scene("shoulder-track");
  Simulator<3> seeded(s);
  for (ChainDesc& c : s.mechanism.chains) c.joints[1].lower = M_PI, c.joints[1].upper = 2.0 * M_PI;
  Simulator<3> turned(s);
  for (int r = 0; r < 3; ++r)
    for (int j = 0; j < 3; ++j) {
      const double turn = j == 1 ? 2.0 * M_PI : 0.0;
      EXPECT_NEAR(turned.phi()[r * 3 + j], seeded.phi()[r * 3 + j] + turn, 1e-9) << r << " " << j;
    }
}

// The other branch picked by a range on the first joint only: its base angle
// is the other branch's, the seeded solution (first joint outside) is not taken.
TEST(Assembly, ARangeOnTheFirstJointPicksTheOtherBranch) {
  Scene s = test::scene("shoulder-track");
  Simulator<3> down(s);
  for (ChainDesc& c : s.mechanism.chains) c.joints[1].lower = 0.0, c.joints[1].upper = M_PI;  // the elbows' other branch
  Simulator<3> up(s);
  for (int r = 0; r < 3; ++r) ASSERT_GT(std::abs(up.phi()[r * 3] - down.phi()[r * 3]), 0.1) << "two branches " << r;
  for (int r = 0; r < 3; ++r) {
    ChainDesc& c = s.mechanism.chains[r];
    c.joints[1].lower = -1e300, c.joints[1].upper = 1e300;
    const double b = up.phi()[r * 3];
    c.joints[0].lower = b - 0.05, c.joints[0].upper = b + 0.05;
  }
  Simulator<3> picked(s);
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(picked.phi()[r * 3], up.phi()[r * 3], 1e-9) << r;
}

// Reachable, but only with an elbow outside its declared branch.
TEST(Assembly, OnlyOutsideTheRangesNamesTheJoint) {
  Scene s = test::scene("shoulder-track");
  for (ChainDesc& c : s.mechanism.chains) c.joints[1].lower = 0.5, c.joints[1].upper = 0.6;
  try {
    Simulator<3> sim(s);
    FAIL() << "no elbow angle in [0.5, 0.6] closes the loops at home";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no assembly within the joint ranges"), std::string::npos) << m;
    EXPECT_NE(m.find("outside its range [0.5, 0.6]"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace loopsim
