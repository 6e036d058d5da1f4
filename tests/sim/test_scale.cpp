// The mechanism's length L (sim/model/scale.hpp), the unit of the closure
// residuals, the IK damping and the partition score: a property of the
// mechanism's shape, so it does not move or turn with the mechanism, and it
// grows with its lengths.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "sim/model/scale.hpp"

namespace loopsim {
namespace {

// The whole mechanism moved by (R, v): every chain's first joint (placed in
// the world frame) and the home pose.
MechanismDesc moved(MechanismDesc m, const Eigen::Matrix3d& R, const Eigen::Vector3d& v) {
  for (ChainDesc& c : m.chains) {
    c.joints[0].origin.p = R * c.joints[0].origin.p + v;
    c.joints[0].origin.R = R * c.joints[0].origin.R;
  }
  m.home.p = R * m.home.p + v;
  m.home.R = R * m.home.R;
  return m;
}

template <int N>
void check_length(const char* scene_name, const Eigen::Vector3d& axis) {
  const MechanismDesc m = test::scene(scene_name).mechanism;
  const double L = build_model<N>(m).length;
  ASSERT_GT(L, 0.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, axis).toRotationMatrix();
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(3.0, -2.0, 0.0), Eigen::Vector3d(-40.0, 15.0, 0.0)}) {
    const Eigen::Vector3d shift = N == 3 ? v : Eigen::Vector3d(v.x(), v.y(), 7.0);
    EXPECT_NEAR(build_model<N>(moved(m, Eigen::Matrix3d::Identity(), shift)).length, L, 1e-12 * L) << scene_name;
    EXPECT_NEAR(build_model<N>(moved(m, R, shift)).length, L, 1e-12 * L) << scene_name;
  }
}

TEST(Scale, TheLengthDoesNotMoveOrTurnWithTheMechanism) {
  check_length<3>("shoulder-track", Eigen::Vector3d::UnitZ());
  check_length<3>("rpr-track", Eigen::Vector3d::UnitZ());
  check_length<6>("stewart-track", Eigen::Vector3d(1.0, 2.0, 0.5).normalized());
  check_length<6>("hexapod-track", Eigen::Vector3d(0.3, -1.0, 2.0).normalized());
}

}  // namespace
}  // namespace loopsim
