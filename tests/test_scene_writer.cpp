// save_scene (sim/scene_writer.hpp): a saved scene loads back into the same
// settings and simulates to the same bits.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

#include "fixtures.hpp"
#include "sim/scene_writer.hpp"
#include "sim/simulation.hpp"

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
