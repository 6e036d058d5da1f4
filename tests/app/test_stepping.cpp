// The stepping of Simulator<N> on hard cases: rk45 (error- and
// energy-controlled), the per-step energy-defect check, divergence, joint
// ranges while running, the partition rule, and the zero-order-hold
// convention of the effort rows (a run replayed from its own efforts).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>
#include <string>

#include <unistd.h>

#include "fixtures.hpp"
#include "run_loopsim.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/torque_csv.hpp"

using namespace loopsim;
using loopsim::test::scene;

namespace {

struct RunResult {
  double balance = 0.0;       // E(T) - E(0) - W(T), J
  double work_abs = 0.0;      // |W(T)|
  double defect_worst = 0.0;  // largest relative energy defect of a step
  long switches = 0, steps = 0;
  std::string error;          // SimulationError's message, empty when it finished
};

RunResult run(const Scene& s) {
  std::unique_ptr<Simulation> sim = make_simulation(s);
  Snapshot snap;
  sim->observe(snap);
  const double e0 = snap.energy;
  RunResult r;
  const long n = std::lround(s.duration / s.solver.dt);
  try {
    for (long i = 0; i < n; ++i) sim->step();
  } catch (const SimulationError& e) {
    r.error = e.what();
  }
  sim->observe(snap);
  r.balance = snap.energy - e0 - snap.work;
  r.work_abs = std::abs(snap.work);
  r.defect_worst = sim->defect_worst();
  r.switches = sim->partition_switches();
  r.steps = sim->rk45_steps();
  return r;
}

// The shoulder falling from home under gravity in its own plane, unactuated:
// chain extensions and changes of the independent joints on the way.
Scene shoulder_fall() {
  Scene s = scene("shoulder-coast");
  s.gravity = Eigen::Vector3d(0, -9.81, 0);
  s.initial.actuated_velocities.assign(3, 0.0);
  s.duration = 3.0;
  return s;
}

// The Stewart platform driven by large leg-length sines out of phase, beyond
// its strokes (limits ignored): its platform passes close to direct-kinematic
// (type-2) singularities, where the dynamics in the legs' coordinates turn
// steep.
Scene stewart_hard() {
  Scene s = scene("stewart-sway");
  s.actuator.amplitude = {0.3, 0.3, -0.3, -0.3, 0.3, -0.3};
  s.actuator.phase = {0, 1, 2, 3, 4, 5};
  s.limits = Policy::Ignore;
  s.duration = 1.0;
  return s;
}

Scene with(Scene s, Integrator i, double dt = 0.0) {
  s.solver.integrator = i;
  if (dt > 0) s.solver.dt = dt;
  return s;
}

}  // namespace

TEST(Rk45, CarriesShoulderCoastOverSixtySecondsAtTheTolerance) {
  Scene s = with(scene("shoulder-coast"), Integrator::Rk45);
  s.duration = 60.0;
  s.solver.tol = 1e-9;
  const RunResult r = run(s);
  ASSERT_EQ(r.error, "");
  EXPECT_GT(r.switches, 20);  // through the type-2 crossings and chain extensions
  EXPECT_LT(std::abs(r.balance), 1e-8);
  // a looser tolerance is measurably worse where the steps are not capped by
  // dt (unactuated: dt is only the output grid)
  s.solver.tol = 1e-6;
  s.solver.dt = 1e-2;
  s.duration = 20.0;
  Scene tight = s;
  tight.solver.tol = 1e-10;
  EXPECT_LT(std::abs(run(tight).balance), std::abs(run(s).balance));
}

TEST(Rk45, CarriesAPassiveFallOfTheShoulder) {
  Scene s = with(shoulder_fall(), Integrator::Rk45);
  const RunResult r = run(s);
  ASSERT_EQ(r.error, "");
  EXPECT_GT(r.switches, 5);
  EXPECT_LT(std::abs(r.balance), 1e-7);
}

TEST(Rk45, CarriesTheStewartPlatformNearItsTypeTwoSingularities) {
  // rk4 at the control period does not: an energy check (the step's defect or
  // the run's balance) stops it
  const RunResult rk4 = run(with(stewart_hard(), Integrator::Rk4));
  ASSERT_NE(rk4.error, "");
  EXPECT_NE(rk4.error.find("energy "), std::string::npos) << rk4.error;
  EXPECT_NE(rk4.error.find("t = "), std::string::npos);
  EXPECT_NE(rk4.error.find("condition number"), std::string::npos);
  const RunResult r = run(with(stewart_hard(), Integrator::Rk45));
  ASSERT_EQ(r.error, "");
  EXPECT_GT(r.steps, 1000);  // more than one step per interval where it is steep
  EXPECT_LT(std::abs(r.balance), 1e-9 * r.work_abs + 1e-6) << "work " << r.work_abs;
}

TEST(Rk45, AgreesWithRk4AtASmallStepWhereBothAreAccurate) {
  Scene s = scene("stewart-track");
  s.duration = 0.5;
  std::unique_ptr<Simulation> a = make_simulation(with(s, Integrator::Rk45));
  std::unique_ptr<Simulation> b = make_simulation(with(s, Integrator::Rk4, 1e-4));
  Snapshot sa, sb;
  for (int k = 0; k < 500; ++k) {
    a->step();
    for (int j = 0; j < 10; ++j) b->step();
  }
  a->observe(sa);
  b->observe(sb);
  EXPECT_NEAR(sa.t, sb.t, 1e-12);
  EXPECT_LT((sa.bodies[0].x - sb.bodies[0].x).norm(), 1e-8);
}

TEST(EnergyDefect, NeverFiresOnTheReferenceScenesAtTheirSettings) {
  for (const char* name : {"shoulder-track", "stewart-track", "shoulder-coast", "stewart-sway"}) {
    const RunResult r = run(scene(name));
    ASSERT_EQ(r.error, "") << name;
    // two orders of magnitude below the limit
    EXPECT_LT(r.defect_worst, 1e-2 * scene(name).solver.defect_max) << name;
  }
}

TEST(EnergyDefect, WarnCountsAndIgnoreRunsOn) {
  Scene s = with(stewart_hard(), Integrator::Rk4);
  s.solver.on_defect = Policy::Warn;
  std::unique_ptr<Simulation> sim = make_simulation(s);
  const long n = std::lround(s.duration / s.solver.dt);
  try {
    for (long i = 0; i < n; ++i) sim->step();
  } catch (const SimulationError&) {
    // a later failure (projection) may still stop it; the warnings are kept
  }
  EXPECT_GT(sim->warnings().defect_steps, 0);
  EXPECT_NE(sim->warnings().first_defect.find("energy defect"), std::string::npos);
  EXPECT_GT(sim->defect_worst(), s.solver.defect_max);
}

TEST(Divergence, IsNamedAsSuchBeforeAnyRowGoesWrong) {
  Scene s = scene("stewart-track");
  s.actuator.kp = 1e300;
  Snapshot snap;
  std::string error;
  try {
    std::unique_ptr<Simulation> sim = make_simulation(s);
    for (int i = 0; i < 5000; ++i) {
      sim->step();
      sim->observe(snap);  // every state it hands out is a sane one
      ASSERT_TRUE(std::isfinite(snap.energy));
      ASSERT_LT(snap.closure_pos, 1e-6);
    }
  } catch (const SimulationError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("diverged"), std::string::npos) << error;
  EXPECT_EQ(error.find("singular"), std::string::npos) << error;
}

TEST(Divergence, AbsurdInitialRatesAreBadInput) {
  Scene s = scene("stewart-track");
  s.initial.actuated_velocities.assign(6, 1e308);
  EXPECT_THROW(make_simulation(s), InputError);
}

TEST(JointRanges, ACoastingSliderStopsAtItsStroke) {
  Scene s = scene("stewart-sway");
  s.actuator.kind = ActuatorLaw::Kind::None;
  s.gravity.setZero();
  s.initial.actuated_velocities = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5};  // rising: the legs reach 1.5 m
  s.duration = 2.0;
  const RunResult r = run(s);
  EXPECT_NE(r.error.find("left its range"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("slider"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("1.5"), std::string::npos) << r.error;
  // warn: runs to the end and counts
  s.limits = Policy::Warn;
  std::unique_ptr<Simulation> sim = make_simulation(s);
  for (int i = 0; i < 2000; ++i) sim->step();
  EXPECT_GT(sim->warnings().limit_steps, 0);
  // the shoulder's elbow interval selects the assembly branch only: a chain
  // through full extension leaves it (shoulder-coast passes three) and runs on
  EXPECT_EQ(run(scene("shoulder-coast")).error, "");
}

// Every state a run hands out before it stops at a stroke is within the
// stroke: the check comes in the step that leaves it, not one later.
TEST(JointRanges, NoStateHandedOutIsBeyondTheStroke) {
  Scene s = scene("stewart-sway");
  s.actuator.kind = ActuatorLaw::Kind::None;
  s.gravity.setZero();
  s.initial.actuated_velocities = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  std::unique_ptr<Simulation> sim = make_simulation(s);
  Snapshot snap;
  double highest = 0.0;
  bool stopped = false;
  for (int i = 0; i < 2000 && !stopped; ++i) {
    try {
      sim->step();
    } catch (const SimulationError&) {
      stopped = true;
      break;
    }
    sim->observe(snap);
    for (double q : snap.q_a) highest = std::max(highest, q);
  }
  ASSERT_TRUE(stopped);
  EXPECT_LE(highest, 1.5);
  EXPECT_GT(highest, 1.5 - 0.5 * 2 * s.solver.dt) << "the last state handed out is within a step of the stroke";
}

TEST(JointRanges, InitialActuatedPositionsOutsideTheStrokeAreBadInput) {
  Scene s = scene("stewart-track");
  s.initial.actuated_positions.assign(6, 1.55);  // stroke 0.9 .. 1.5
  EXPECT_THROW(make_simulation(s), InputError);
}

TEST(PartitionRule, RK4KeepsItsAccuracyThroughTheSwitches) {
  // At dt 1 ms the fall's balance error is what rk4 makes in the smooth
  // parts; the earlier rule (search at 8x, return at 4x) lost 1.5e-2 J in one
  // crossing of this fall.
  const RunResult r = run(with(shoulder_fall(), Integrator::Rk4));
  ASSERT_EQ(r.error, "");
  EXPECT_GT(r.switches, 5);
  EXPECT_LT(std::abs(r.balance), 1e-3);
  Scene old = with(shoulder_fall(), Integrator::Rk4);
  old.solver.partition_search = 8.0;
  old.solver.partition_return = 4.0;
  EXPECT_GT(std::abs(run(old).balance), 10 * std::abs(r.balance));
}

// The rule of partition.hpp, step by step through shoulder-coast's seven
// switches: a return to the actuated joints happens only where their score is
// below partition_return x its start value, never between that and the search
// threshold.
TEST(PartitionRule, ReturnsToTheActuatedJointsOnlyBelowTheReturnThreshold) {
  const Scene s = scene("shoulder-coast");
  Simulator<3> sim(s);
  const Model<3>& m = sim.model();
  auto actuated_score = [&] {
    Data<3> d = sim.data();
    for (int r = 0; r < 3; ++r) d.indep[r] = m.chains[r].actuated;
    open_chain_positions(m, d, sim.phi());
    return partition_score(m, d);
  };
  const double home = std::max(1.0, actuated_score());
  int returns = 0, kept_between = 0;
  for (long k = 0; k < std::lround(s.duration / s.solver.dt); ++k) {
    const bool was_actuated = sim.independent_is_actuated();
    const double score = actuated_score() / home;
    sim.step();
    if (was_actuated) continue;
    if (sim.independent_is_actuated()) {
      ++returns;
      EXPECT_LT(score, s.solver.partition_return) << "t = " << sim.time();
    } else if (score >= s.solver.partition_return && score < s.solver.partition_search) {
      ++kept_between;
    }
  }
  EXPECT_GT(returns, 0);
  EXPECT_GT(kept_between, 0) << "states between the thresholds were seen";
}

// Row k of the effort is the effort held from t_k on: a run driven by the
// efforts of another run's rows (law "csv") is the same run, to round-off.
TEST(ZeroOrderHold, ReplayingTheEffortRowsReproducesTheRun) {
  Scene s = scene("stewart-track");
  s.duration = 1.0;
  std::unique_ptr<Simulation> sim = make_simulation(s);
  const std::string csv = ::testing::TempDir() + "loopsim_zoh_replay_" + std::to_string(::getpid()) + ".csv";
  std::vector<Snapshot> rows;
  {
    std::ofstream f(csv);
    f << "t,tau_a0,tau_a1,tau_a2,tau_a3,tau_a4,tau_a5\n";
    f.precision(17);
    Snapshot snap;
    for (int k = 0; k <= 1000; ++k) {
      if (k > 0) sim->step();
      sim->observe(snap);
      rows.push_back(snap);
      f << snap.t;
      for (double v : snap.tau_a) f << "," << v;
      f << "\n";
    }
  }
  // row k is the law's effort at t_k on row k's own state (row 0 included)
  const ActuatorLaw& law = sim->scene().actuator;
  for (const Snapshot& r : rows)
    for (int i = 0; i < 6; ++i)
      ASSERT_NEAR(r.tau_a[i], law.effort(i, r.t, r.q_a[i], r.qd_a[i]), 1e-9 * (1 + std::abs(r.tau_a[i])))
          << "t = " << r.t;
  Scene replay = s;
  replay.actuator = ActuatorLaw();
  replay.actuator.kind = ActuatorLaw::Kind::Csv;
  load_torque_csv(replay.actuator, csv, 6);
  std::unique_ptr<Simulation> again = make_simulation(replay);
  Snapshot snap;
  double dev = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    again->step();
    again->observe(snap);
    dev = std::max(dev, (snap.bodies[0].x - rows[k].bodies[0].x).norm());
    for (int i = 0; i < 6; ++i) ASSERT_EQ(snap.tau_a[i], rows[k].tau_a[i]) << "row " << k;
  }
  EXPECT_LT(dev, 1e-12);
  std::remove(csv.c_str());
}

// The same through the command line: `simulate`'s own CSV as the torque
// history of a `law: csv` scene gives the same rows.
TEST(ZeroOrderHold, SimulateThenCsvReplayGivesTheSameRows) {
  test::ScratchDir dir("loopsim_zoh_cli");
  const std::string first = (dir.path() / "first.csv").string(), second = (dir.path() / "second.csv").string();
  ASSERT_EQ(test::run_loopsim({"simulate", test::scene_path("stewart-track"), "--duration", "0.5", "--out", first},
                              dir.path()).code, 0);
  const std::string mech = std::string(LOOPSIM_ASSETS) + "/mechanisms/stewart_platform.json";
  const std::string replay = (dir.path() / "replay.json").string();
  std::ofstream(replay) << R"({"name": "replay", "mechanism": ")" << mech
                        << R"(", "gravity": [0, 0, -9.81], "duration": 0.5,
    "actuator": {"law": "csv", "file": "first.csv", "period": 0.001},
    "solver": {"method": "ictm", "integrator": "rk4", "dt": 0.001, "projection": true}})";
  const test::RunResult r = test::run_loopsim({"simulate", replay, "--out", second}, dir.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream a(first), b(second);
  std::string la, lb;
  std::getline(a, la);
  std::getline(b, lb);
  ASSERT_EQ(la, lb);  // same columns
  // columns: t, q_a0..5, qd_a0..5, tau_a0..5, platform.x ..
  int rows = 0;
  double dev = 0.0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    std::vector<double> x, y;
    for (auto* p : {&la, &lb}) {
      std::vector<double>& v = p == &la ? x : y;
      std::stringstream ss(*p);
      std::string cell;
      while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    }
    ASSERT_EQ(x.size(), y.size());
    for (int c = 13; c < 19; ++c) ASSERT_EQ(x[c], y[c]) << "tau column " << c - 13 << " at t = " << x[0];
    for (int c = 19; c < 22; ++c) dev = std::max(dev, std::abs(x[c] - y[c]));
    ++rows;
  }
  EXPECT_EQ(rows, 501);
  EXPECT_LT(dev, 1e-12);
  dir.remove();
}
