// The explicit Runge-Kutta schemes of integrators.hpp (heun, bs3, rk4)
// converge at their order on a coasting mechanism and track an actuated one.
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace loopsim {
namespace {

// Platform position after `duration` of shoulder-coast (unactuated: no
// zero-order hold to limit the order), projection on.
Eigen::Vector3d coast_end(Integrator integ, double dt, double duration) {
  Scene s = test::scene("shoulder-coast");
  s.solver.integrator = integ;
  s.solver.dt = dt;
  s.solver.projection = true;
  s.duration = duration;
  Simulator<3> sim(s);
  const long n = std::lround(duration / dt);
  for (long i = 0; i < n; ++i) sim.step();
  Snapshot snap;
  sim.observe(snap);
  return snap.bodies[0].x;
}

// error(2 dt) / error(dt) against a fine rk4 reference: about 2^order.
double halving_ratio(Integrator integ, double dt, double duration, const Eigen::Vector3d& ref) {
  const double coarse = (coast_end(integ, 2 * dt, duration) - ref).norm();
  const double fine = (coast_end(integ, dt, duration) - ref).norm();
  std::printf("[ %s ] error at dt %.3g: %.3e m, at %.3g: %.3e m, ratio %.2f\n", integrator_name(integ), 2 * dt,
              coarse, dt, fine, coarse / fine);
  return coarse / fine;
}

TEST(Integrators, HeunAndBogackiShampineConvergeAtTheirOrder) {
  const double duration = 0.5;
  const Eigen::Vector3d ref = coast_end(Integrator::Rk4, 1.25e-4, duration);
  const double heun = halving_ratio(Integrator::Heun, 2e-3, duration, ref);
  const double bs3 = halving_ratio(Integrator::Bs3, 2e-3, duration, ref);
  const double rk4 = halving_ratio(Integrator::Rk4, 2e-3, duration, ref);
  EXPECT_GT(heun, 3.0);  // 4 for second order
  EXPECT_LT(heun, 5.5);
  EXPECT_GT(bs3, 6.0);  // 8 for third order
  EXPECT_LT(bs3, 11.0);
  EXPECT_GT(rk4, 12.0);  // 16
}

TEST(Integrators, NamesParseBack) {
  for (Integrator i : {Integrator::Euler, Integrator::SymplecticEuler, Integrator::Heun, Integrator::Bs3,
                       Integrator::Rk4, Integrator::Rk45}) {
    Integrator back = Integrator::Euler;
    ASSERT_TRUE(parse_integrator(integrator_name(i), back)) << integrator_name(i);
    EXPECT_EQ(back, i);
  }
}

// On an actuated Stewart run at the 1 ms control period both pass the
// per-step energy-defect check and stay near rk4's trajectory.
TEST(Integrators, NewSchemesTrackStewartNearRk4) {
  auto end = [](Integrator integ) {
    Scene s = test::scene("stewart-track");
    s.solver.integrator = integ;
    s.duration = 0.2;
    Simulator<6> sim(s);
    for (int i = 0; i < 200; ++i) sim.step();
    Snapshot snap;
    sim.observe(snap);
    return snap.bodies[0].x;
  };
  const Eigen::Vector3d rk4 = end(Integrator::Rk4);
  const double heun = (end(Integrator::Heun) - rk4).norm(), bs3 = (end(Integrator::Bs3) - rk4).norm();
  std::printf("[ stewart-track 0.2 s ] heun %.3e m, bs3 %.3e m from rk4\n", heun, bs3);
  EXPECT_LT(heun, 1e-5);
  EXPECT_LT(bs3, 1e-6);
  EXPECT_LT(bs3, heun);
}

}  // namespace
}  // namespace loopsim
