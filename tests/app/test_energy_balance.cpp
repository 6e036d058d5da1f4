// The energy checks are relative to the motion's own energy: a coast of the
// Stewart platform through its pure-yaw type-2 singularity on the actuated
// legs stops or keeps rk4's balance; the reference scenes never trip them; a
// start that is not finite is bad input, and no row with a non-finite cell is
// written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "fixtures.hpp"
#include "run_loopsim.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

using test::scene;

// The Stewart platform coasting without gravity, unactuated, strokes ignored,
// from a pure yaw rate (rad/s) about its vertical axis: its yaw reaches the
// type-2 singularity of the actuated legs (condition number of [G_u^a] past 1e4).
Scene yaw_coast(double yaw_rate, bool adaptive, double dt) {
  Scene s = load_scene(test::data_path("stewart-spin"));
  s.name = "yaw-coast";
  s.duration = 4.0;
  s.limits = Policy::Ignore;
  s.solver.integrator = Integrator::Rk4;
  s.solver.dt = dt;
  s.solver.adaptive_partition = adaptive;
  Simulator<6> at_home(s);
  Eigen::Matrix<double, 6, 1> twist;
  twist << 0, 0, 0, 0, 0, yaw_rate;  // (v, w) about the platform origin
  const Eigen::Matrix<double, 6, 1> legs = at_home.data().G_ua * twist;
  s.initial.actuated_velocities.assign(legs.data(), legs.data() + 6);
  return s;
}

struct Outcome {
  std::string error;  // the SimulationError's message, or empty
  double balance = 0.0;  // |E - E0 - W| at the end, J
  double kinetic = 0.0;  // kinetic energy at the start, J
  double balance_worst = 0.0, defect_worst = 0.0;
};

Outcome run(const Scene& s) {
  Outcome o;
  std::unique_ptr<Simulation> sim = make_simulation(s);
  Snapshot snap;
  sim->observe(snap);
  const double e0 = snap.energy;
  o.kinetic = e0;  // no gravity in these scenes: all of it is kinetic
  try {
    for (long i = std::lround(s.duration / s.solver.dt); i > 0; --i) sim->step();
    sim->observe(snap);
  } catch (const SimulationError& e) {
    o.error = e.what();
  }
  o.balance = std::abs(snap.energy - e0 - snap.work);
  o.balance_worst = sim->balance_worst();
  o.defect_worst = sim->defect_worst();
  return o;
}

TEST(EnergyBalance, ActuatedCoastThroughTheYawSingularityStopsOrKeepsRk4sBalance) {
  for (double dt : {1e-3, 5e-4})
    for (double yaw_rate : {0.7, 1.0, 1.5}) {
      const Scene s = yaw_coast(yaw_rate, false, dt);
      const Outcome o = run(s);
      const double limit = balance_limit(s.solver, 1.0);
      if (o.error.empty()) {
        EXPECT_LE(o.balance, limit * o.kinetic) << "dt " << dt << " yaw rate " << yaw_rate;
      } else {
        EXPECT_NE(o.error.find("energy"), std::string::npos) << o.error;
        EXPECT_NE(o.error.find("condition number"), std::string::npos) << o.error;
      }
      // and the check is what stopped it: unchecked, the same coast does not keep its energy
      Scene unchecked = s;
      unchecked.solver.on_defect = Policy::Ignore;
      const Outcome u = run(unchecked);
      EXPECT_GT(u.balance, limit * u.kinetic) << "dt " << dt << " yaw rate " << yaw_rate << ": " << u.error;
    }
}

TEST(EnergyBalance, AdaptiveCoastThroughTheYawSingularityKeepsRk4sBalance) {
  for (double yaw_rate : {0.7, 1.5}) {
    const Outcome o = run(yaw_coast(yaw_rate, true, 1e-3));
    ASSERT_EQ(o.error, "");
    EXPECT_LT(o.balance, 1e-8 * o.kinetic) << yaw_rate;
  }
}

TEST(EnergyBalance, ReferenceScenesStayFarBelowTheirOrdersLimit) {
  for (const char* name : {"shoulder-track", "stewart-track", "shoulder-coast", "stewart-sway"})
    for (Integrator i : {Integrator::Heun, Integrator::Bs3, Integrator::Rk4, Integrator::Rk45}) {
      Scene s = scene(name);
      s.solver.integrator = i;
      const Outcome o = run(s);
      ASSERT_EQ(o.error, "") << name << " " << integrator_name(i);
      EXPECT_LT(o.balance_worst, 0.2 * balance_limit(s.solver, 1.0)) << name << " " << integrator_name(i);
    }
}

// Explicit Euler at 1 ms cannot hold stewart-track's energy (its PD gains
// make it lose a tenth of the motion's energy within 20 ms): the run says so.
TEST(EnergyBalance, ExplicitEulerAtOneMillisecondStopsOnStewartTrack) {
  Scene s = scene("stewart-track");
  s.solver.integrator = Integrator::Euler;
  const Outcome o = run(s);
  EXPECT_NE(o.error.find("energy balance"), std::string::npos) << o.error;
  // a hundred times finer it is within its order's limit
  s.solver.dt = 1e-5;
  s.duration = 0.05;
  s.actuator.period = 1e-5;
  const Outcome fine = run(s);
  EXPECT_EQ(fine.error, "");
}

TEST(EnergyBalance, TheLimitFollowsTheOrder) {
  SolverSettings s;
  s.integrator = Integrator::Rk4;
  EXPECT_DOUBLE_EQ(balance_limit(s, 1.0), 1e-4);
  s.integrator = Integrator::Heun;
  EXPECT_DOUBLE_EQ(balance_limit(s, 1.0), 2e-3);
  s.integrator = Integrator::Rk45;
  EXPECT_DOUBLE_EQ(balance_limit(s, 2.0), 5e-7);
  s.balance_max = 0.25;
  EXPECT_DOUBLE_EQ(balance_limit(s, 1.0), 0.25);
}

namespace fs = std::filesystem;

// A scene file next to the assets' mechanisms with one field replaced.
fs::path write_scene(const fs::path& dir, const std::string& name, const std::string& gravity) {
  std::ifstream in(test::scene_path("stewart-track"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string key = "\"mechanism\": \"";
  text.replace(text.find(key) + key.size(), 2, std::string(LOOPSIM_ASSETS) + "/scenes/..");
  const size_t g = text.find("\"gravity\"");
  text.replace(g, text.find(']', g) + 1 - g, "\"gravity\": " + gravity);
  const fs::path p = dir / (name + ".json");
  std::ofstream(p) << text;
  return p;
}

TEST(NonFinite, AStartWhoseEnergyIsNotFiniteIsBadInputAndWritesNoRow) {
  const fs::path dir = fs::temp_directory_path() / ("loopsim_nonfinite_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path scene_file = write_scene(dir, "huge-gravity", "[1e308, 0, 0]");
  const test::RunResult r = test::run_loopsim({"simulate", scene_file.string(), "--out", (dir / "o.csv").string()}, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  if (fs::exists(dir / "o.csv")) {
    const std::string csv = test::slurp(dir / "o.csv");
    EXPECT_EQ(csv.find("inf"), std::string::npos);
    EXPECT_LE(std::count(csv.begin(), csv.end(), '\n'), 1) << "a header at most";
  }
  fs::remove_all(dir);
}

TEST(NonFinite, ObserveRefusesAStateThatIsNotFinite) {
  Simulator<6> sim(scene("stewart-track"));
  PhiVector<6> phi = sim.phi();
  phi[0] = std::numeric_limits<double>::infinity();
  sim.set_state(phi, sim.qd_a());
  Snapshot s;
  EXPECT_THROW(sim.observe(s), SimulationError);
}

// A step far too coarse for a fast spin leaves the loops too open for the
// projection to close: the stop names the time and the condition numbers.
TEST(Projection, AFailureNamesTheTimeAndTheConditionNumbers) {
  Scene s = load_scene(test::data_path("stewart-spin"));
  for (double& v : s.initial.actuated_velocities) v *= 20.0;
  s.limits = Policy::Ignore;
  s.solver.dt = 0.01;
  s.solver.on_defect = Policy::Ignore;
  s.solver.adaptive_partition = false;
  s.duration = 1.0;
  const Outcome o = run(s);
  ASSERT_NE(o.error.find("loop-closure projection failed"), std::string::npos) << o.error;
  EXPECT_NE(o.error.find("t = "), std::string::npos) << o.error;
  EXPECT_NE(o.error.find("condition number of [G_u^a]"), std::string::npos) << o.error;
  EXPECT_NE(o.error.find("chain Jacobians"), std::string::npos) << o.error;
}

}  // namespace
}  // namespace loopsim
