// The committed mechanism files and scenes carry exactly the reference
// numbers (every mass, inertia and length) that all comparisons use.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.hpp"

namespace loopsim {
namespace {

constexpr double kExact = 1e-12;
double rad(double deg) { return deg * M_PI / 180.0; }

TEST(Assets, PlanarShoulderMatchesTheSpec) {
  Simulator<3> sim(test::scene("shoulder-track"));
  const MechanismDesc& m = sim.scene().mechanism;
  EXPECT_EQ(m.task, TaskSpace::Planar);
  EXPECT_DOUBLE_EQ(m.platform.mass, 1.5);
  EXPECT_DOUBLE_EQ(m.platform.inertia(2, 2), 0.016875);
  Data<3>& d = sim.data();
  open_chain_positions(sim.model(), d, sim.phi());
  const double table_B[3][2] = {{0.2437, 0.3250}, {-0.4033, 0.0485}, {0.1596, -0.3735}};
  const double table_q[3] = {-35.6853, 84.3147, -155.6853};
  for (int i = 0; i < 3; ++i) {
    const double a = rad(90 + 120 * i);
    const ChainFrames<double, 3>& f = d.frames[i];
    EXPECT_NEAR((f.p[0] - Eigen::Vector3d(0.5 * std::cos(a), 0.5 * std::sin(a), 0)).norm(), 0, kExact);  // A_i
    EXPECT_NEAR((f.p[2] - Eigen::Vector3d(0.15 * std::cos(a), 0.15 * std::sin(a), 0)).norm(), 0, kExact);  // C_i at home
    EXPECT_NEAR(f.p[1].x(), table_B[i][0], 5e-5);
    EXPECT_NEAR(f.p[1].y(), table_B[i][1], 5e-5);
    EXPECT_NEAR((f.p[1] - f.p[0]).norm(), 0.30, kExact);
    EXPECT_NEAR((f.p[2] - f.p[1]).norm(), 0.30, kExact);
    EXPECT_GT((f.p[2] - f.p[0]).cross(f.p[1] - f.p[0]).z(), 0) << "assembly branch";
    EXPECT_NEAR(sim.q_home()[i] * 180 / M_PI, table_q[i], 5e-5);
    for (const BodyDesc& b : m.chains[i].bodies) {
      EXPECT_DOUBLE_EQ(b.mass, 0.5);
      EXPECT_DOUBLE_EQ(b.com.x(), 0.15);
      EXPECT_DOUBLE_EQ(b.inertia(2, 2), 0.00375);
    }
    EXPECT_EQ(m.chains[i].bodies[0].name, "leg" + std::to_string(i) + ".proximal");
    EXPECT_EQ(m.chains[i].bodies[1].name, "leg" + std::to_string(i) + ".distal");
  }
}

TEST(Assets, StewartPlatformMatchesTheSpec) {
  Simulator<6> sim(test::scene("stewart-track"));
  const MechanismDesc& m = sim.scene().mechanism;
  EXPECT_DOUBLE_EQ(m.platform.mass, 10.0);
  EXPECT_DOUBLE_EQ(m.platform.inertia(0, 0), 0.627083);
  EXPECT_DOUBLE_EQ(m.platform.inertia(2, 2), 1.25);
  Data<6>& d = sim.data();
  open_chain_positions(sim.model(), d, sim.phi());
  const double b[6] = {345, 15, 105, 135, 225, 255}, q[6] = {315, 45, 75, 165, 195, 285};
  for (int i = 0; i < 6; ++i) {
    const ChainFrames<double, 6>& f = d.frames[i];
    const Eigen::Vector3d B(std::cos(rad(b[i])), std::sin(rad(b[i])), 0);
    const Eigen::Vector3d P(0.5 * std::cos(rad(q[i])), 0.5 * std::sin(rad(q[i])), 1.0);
    EXPECT_NEAR((f.p[0] - B).norm(), 0, kExact);
    EXPECT_NEAR((f.p[5] - P).norm(), 0, kExact);
    // closed form: leg length = |P_i - B_i|
    EXPECT_NEAR(sim.q_home()[i], (P - B).norm(), kExact);
    EXPECT_NEAR(sim.q_home()[i], 1.176424, 5e-7);
    EXPECT_NEAR(f.axis[0].dot(Eigen::Vector3d(-std::sin(rad(b[i])), std::cos(rad(b[i])), 0)), 1.0, kExact);
    const Eigen::Vector3d n = (P - B).normalized();
    EXPECT_NEAR(f.axis[1].dot(f.axis[0]), 0, kExact);
    EXPECT_NEAR(f.axis[1].dot(n), 0, kExact);
    EXPECT_NEAR(f.axis[2].dot(n), 1.0, kExact);
    const auto& lower = m.chains[i].bodies[0];
    const auto& upper = m.chains[i].bodies[1];
    EXPECT_DOUBLE_EQ(lower.mass, 1.5);
    EXPECT_DOUBLE_EQ(upper.mass, 0.5);
    EXPECT_NEAR((f.p[lower.link] + f.R[lower.link] * lower.com - (B + 0.35 * n)).norm(), 0, kExact);
    EXPECT_NEAR((f.p[upper.link] + f.R[upper.link] * upper.com - (P - 0.35 * n)).norm(), 0, kExact);
    EXPECT_DOUBLE_EQ(lower.inertia(1, 1), 0.06125);
    EXPECT_DOUBLE_EQ(lower.inertia(0, 0), 0.000675);
    EXPECT_DOUBLE_EQ(upper.inertia(1, 1), 0.0204167);
    EXPECT_DOUBLE_EQ(upper.inertia(0, 0), 0.0001);
    EXPECT_DOUBLE_EQ(m.chains[i].joints[2].lower, 0.90);
    EXPECT_DOUBLE_EQ(m.chains[i].joints[2].upper, 1.50);
  }
  EXPECT_NEAR((d.frames[0].o_P - Eigen::Vector3d(0, 0, 1)).norm(), 0, kExact);
  EXPECT_NEAR((d.frames[0].R_P - Eigen::Matrix3d::Identity()).norm(), 0, kExact);
}

TEST(Assets, ScenariosMatchTheSpec) {
  const Scene st = test::scene("stewart-track");
  EXPECT_DOUBLE_EQ(st.actuator.kp, 20000);
  EXPECT_DOUBLE_EQ(st.actuator.kd, 500);
  EXPECT_DOUBLE_EQ(st.actuator.period, 1e-3);
  EXPECT_DOUBLE_EQ(st.duration, 5);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st.actuator.phase[i], M_PI * i / 3, 1e-15);
  const Scene sw = test::scene("stewart-sway");
  EXPECT_DOUBLE_EQ(sw.actuator.kd, 50);
  EXPECT_DOUBLE_EQ(sw.actuator.frequency, 1.5);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(sw.actuator.amplitude[i], i % 2 ? -0.08 : 0.08);
  const Scene sh = test::scene("shoulder-track");
  EXPECT_DOUBLE_EQ(sh.actuator.kp, 20);
  EXPECT_DOUBLE_EQ(sh.actuator.kd, 1.0);
  EXPECT_DOUBLE_EQ(sh.gravity.y(), -9.81);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sh.actuator.phase[i], 2 * M_PI * i / 3, 1e-15);
  const Scene co = test::scene("shoulder-coast");
  EXPECT_EQ(co.actuator.kind, ActuatorLaw::Kind::None);
  EXPECT_EQ(co.gravity.norm(), 0.0);
  EXPECT_EQ(co.initial.actuated_velocities, (std::vector<double>{1.0, -0.5, 0.3}));
}

}  // namespace
}  // namespace loopsim
