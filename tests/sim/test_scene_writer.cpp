// save_scene (sim/io/scene_writer.hpp): a saved scene loads back into the same
// settings and simulates to the same bits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

#include "fixtures.hpp"
#include "sim/io/scene_writer.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

using namespace loopsim;

namespace {

std::string temp_file(const std::string& tag) {
  return ::testing::TempDir() + "loopsim_scene_" + tag + "_" + std::to_string(::getpid()) + ".json";
}

void expect_same_run(const Scene& a, const Scene& b, int steps) {
  std::unique_ptr<Simulation> x = make_simulation(a), y = make_simulation(b);
  Snapshot sx, sy;
  for (int k = 0; k < steps; ++k) {
    x->step();
    y->step();
  }
  x->observe(sx);
  y->observe(sy);
  for (size_t i = 0; i < sx.bodies.size(); ++i) ASSERT_EQ(sx.bodies[i].x, sy.bodies[i].x) << a.name << " body " << i;
  for (size_t i = 0; i < sx.tau_a.size(); ++i) ASSERT_EQ(sx.tau_a[i], sy.tau_a[i]) << a.name;
  EXPECT_EQ(sx.energy, sy.energy);
}

void check_round_trip(const Scene& s, const std::string& tag) {
  const std::string path = temp_file(tag);
  save_scene(s, path);
  const Scene back = load_scene(path);
  EXPECT_EQ(scene_to_json(s).dump(), scene_to_json(back).dump()) << tag;
  expect_same_run(s, back, 300);
  std::remove(path.c_str());
}

}  // namespace

TEST(SceneWriter, ReferenceScenesRoundTrip) {
  for (const char* name : {"shoulder-track", "stewart-track", "shoulder-coast", "stewart-sway"})
    check_round_trip(test::scene(name), name);
}

TEST(SceneWriter, TunedSettingsRoundTrip) {
  Scene s = test::scene("stewart-track");
  s.name = "tuned";
  s.actuator.kp = 12345.678901234567;
  s.actuator.kd = 321.0 / 7.0;
  s.offset_is_home = false;
  s.actuator.offset = {1.2, 1.21, 1.19, 1.2, 1.18, 1.22};
  s.actuator.frequency = 0.7;
  s.gravity = Eigen::Vector3d(0.1, -0.2, -9.7);
  s.initial.actuated_velocities = {0.01, -0.02, 0.03, 0, 0, 0.005};
  s.solver.integrator = Integrator::Rk45;
  s.solver.tol = 3e-10;
  s.solver.on_defect = Policy::Warn;
  s.limits = Policy::Warn;
  s.ode.erp = 0.35;
  s.ode.dt = 5e-4;
  check_round_trip(s, "tuned");
  Scene pose = test::scene("shoulder-track");
  pose.initial.home = false;
  pose.initial.pose.p = Eigen::Vector3d(0.01, -0.02, 0.0);
  pose.initial.pose.R = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  check_round_trip(pose, "pose");
}

// The constant law (loopsim view's manual sliders): saved, loaded, the same
// efforts held from the first instant on.
TEST(SceneWriter, ConstantLawRoundTrips) {
  Scene s = test::scene("shoulder-track");
  s.name = "manual";
  s.actuator.kind = ActuatorLaw::Kind::Constant;
  s.actuator.constant = {0.5, -0.25, 1.0 / 3.0};
  check_round_trip(s, "manual");
  std::unique_ptr<Simulation> sim = make_simulation(s);
  sim->step();
  Snapshot snap;
  sim->observe(snap);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(snap.tau_a[i], s.actuator.constant[i]);
}

TEST(SceneWriter, AnUnwritablePathIsAWriteError) {
  EXPECT_THROW(save_scene(test::scene("stewart-track"), "/nonexistent-dir/x.json"), WriteError);
}

// Each solver, limits and ODE setting set away from its default is written and
// read back (compared field by field, not through the writer itself).
TEST(SceneWriter, EverySettingAwayFromItsDefaultSurvives) {
  Scene s = test::scene("stewart-track");
  s.name = "every-setting";
  SolverSettings& v = s.solver;
  v.method = Method::Hocm;
  v.integrator = Integrator::Bs3;
  v.dt = 5e-4;
  v.projection = false;
  v.adaptive_partition = false;
  v.partition_search = 5.5;
  v.partition_return = 2.25;
  v.ictm_rcond_min = 3e-7;
  v.singular_rcond_min = 4e-11;
  v.tol = 2e-10;
  v.on_defect = Policy::Warn;
  v.defect_max = 3e-2;
  v.balance_max = 7e-3;
  s.limits = Policy::Ignore;
  s.ode.stepper = OdeStepper::Quick;
  s.ode.iterations = 37;
  s.ode.erp = 0.31;
  s.ode.cfm = 2e-9;
  s.ode.dt = 2.5e-4;
  s.ode.drive = OdeDrive::Replay;
  const std::string path = temp_file("every");
  save_scene(s, path);
  const Scene back = load_scene(path);
  std::remove(path.c_str());
  const SolverSettings d;
  const SolverSettings& b = back.solver;
#define LOOPSIM_EXPECT_KEPT(field) \
  EXPECT_NE(v.field, d.field) << #field " is at its default"; \
  EXPECT_EQ(b.field, v.field) << #field;
  LOOPSIM_EXPECT_KEPT(method);
  LOOPSIM_EXPECT_KEPT(integrator);
  LOOPSIM_EXPECT_KEPT(dt);
  LOOPSIM_EXPECT_KEPT(projection);
  LOOPSIM_EXPECT_KEPT(adaptive_partition);
  LOOPSIM_EXPECT_KEPT(partition_search);
  LOOPSIM_EXPECT_KEPT(partition_return);
  LOOPSIM_EXPECT_KEPT(ictm_rcond_min);
  LOOPSIM_EXPECT_KEPT(singular_rcond_min);
  LOOPSIM_EXPECT_KEPT(tol);
  LOOPSIM_EXPECT_KEPT(on_defect);
  LOOPSIM_EXPECT_KEPT(defect_max);
  LOOPSIM_EXPECT_KEPT(balance_max);
#undef LOOPSIM_EXPECT_KEPT
  EXPECT_EQ(back.limits, Policy::Ignore);
  const OdeSettings o;
  EXPECT_NE(s.ode.stepper, o.stepper);
  EXPECT_EQ(back.ode.stepper, s.ode.stepper);
  EXPECT_EQ(back.ode.iterations, s.ode.iterations);
  EXPECT_EQ(back.ode.erp, s.ode.erp);
  EXPECT_EQ(back.ode.cfm, s.ode.cfm);
  EXPECT_EQ(back.ode.dt, s.ode.dt);
  EXPECT_EQ(back.ode.drive, s.ode.drive);
}
