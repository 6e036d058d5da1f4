// The ODE comparison world (sim/ode/ode_world.hpp, sim/ode/ode_compare.hpp): it is the
// minimal model's mechanism at the start, tracks it within a derived bound,
// converges to it with dt, measures its own loop-closure violation correctly,
// and `loopsim simulate --compare-ode` adds its columns without touching the
// minimal model's.
//
// The tracking bound. dWorldStep integrates semi-implicit Euler,
// v_{n+1} = v_n + dt a_n, x_{n+1} = x_n + dt v_{n+1}: positions advance with
// the velocity at the end of each step, half a step ahead. For a body with
// acceleration a(t) the position error after n steps is this half-step lag,
// e(t_n) = (dt / 2) (v(t_n) - v(0)) plus a velocity-error integral of the
// same order, and for a platform whose closed-loop (PD-servoed, damped) error
// dynamics do not amplify it, |e(t)| <= (dt / 2) * integral_0^t |a_P(s)| ds.
// At the start (constant acceleration) this holds with equality. Two smaller
// terms add to it: ODE's own constraint drift, bounded by its largest
// loop-closure violation c_ode, and the minimal model's error (RK4 at the
// same dt: about 1e-14 m between dt 1e-4 and 5e-5, negligible). So over
// [0, T]:
//
//     max_t |x_P^ode(t) - x_P(t)| <= B = (dt / 2) * integral_0^T |a_P| ds + c_ode
//
// with a_P from the minimal model's run (the total variation of the platform
// velocity). At dt = 1e-4 over 1 s: integral |a_P| = 1.79 m/s (shoulder-track)
// and 1.64 m/s (stewart-track), so B = 8.9e-5 m and 8.2e-5 m, below 1e-3 m;
// measured 2.7e-5 m and 2.2e-5 m.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;

constexpr double kCoincide = 1e-12;   // home and rest: the two worlds are the same bodies
constexpr double kBoundCap = 1e-3;    // the derived bound must itself stay below this
constexpr double kClosureTol = 1e-12; // closure measure against a hand-made displacement

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }

void expect_same_bodies(const Snapshot& a, const Snapshot& b, double tol) {
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < a.bodies.size(); ++i) {
    EXPECT_LT((a.bodies[i].x - b.bodies[i].x).norm(), tol) << "body " << i;
    EXPECT_LT(rotation_angle(a.bodies[i].q, b.bodies[i].q), tol) << "body " << i;
    EXPECT_LT((a.bodies[i].v - b.bodies[i].v).norm(), tol) << "body " << i;
    EXPECT_LT((a.bodies[i].w - b.bodies[i].w).norm(), tol) << "body " << i;
  }
}

// --- structure ------------------------------------------------------------------

TEST(OdeWorld, HasOneBodyPerRigidBodyAndOneJointPerMechanismJoint) {
  {
    auto sim = make_simulation(test::scene("shoulder-track"));
    OdeComparison cmp(*sim);
    EXPECT_EQ(cmp.world().body_count(), 7);
    const OdeJointCounts n = cmp.world().joint_counts();
    EXPECT_EQ(n.hinge, 9);
    EXPECT_EQ(n.slider + n.universal + n.ball, 0);
  }
  {
    auto sim = make_simulation(test::scene("stewart-track"));
    OdeComparison cmp(*sim);
    EXPECT_EQ(cmp.world().body_count(), 13);
    const OdeJointCounts n = cmp.world().joint_counts();
    EXPECT_EQ(n.universal, 6);
    EXPECT_EQ(n.slider, 6);
    EXPECT_EQ(n.ball, 6);
    EXPECT_EQ(n.hinge, 0);
  }
}

// --- home and rest --------------------------------------------------------------

// Every physics check below runs on the reference mechanisms and on their
// variants with the platform's centre of mass off its frame origin and full
// (non-diagonal) inertias (tests/data/).
struct SceneCase {
  const char* label;
  std::string file;
};
std::ostream& operator<<(std::ostream& o, const SceneCase& c) { return o << c.label; }
std::string case_name(const ::testing::TestParamInfo<SceneCase>& info) { return info.param.label; }

const SceneCase kTrackScenes[] = {
    {"ShoulderTrack", test::scene_path("shoulder-track")},
    {"StewartTrack", test::scene_path("stewart-track")},
    {"OffCentreFullInertiaShoulderTrack", test::data_path("shoulder-offset-track")},
    {"OffCentreFullInertiaStewartTrack", test::data_path("stewart-offset-track")},
};

void check_home_and_rest(const std::string& name) {
  Scene s = load_scene(name);
  s.gravity.setZero();
  s.actuator = ActuatorLaw{};  // none: the mechanism stays at rest
  auto sim = make_simulation(s);
  OdeComparison cmp(*sim);
  Snapshot a, b;
  sim->observe(a);
  cmp.world().observe(b);
  expect_same_bodies(a, b, kCoincide);
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_LT((a.joints[j].p - b.joints[j].p).norm(), kCoincide) << "joint " << j;
    EXPECT_LT((a.joints[j].axis - b.joints[j].axis).norm(), kCoincide) << "joint " << j;
  }
  for (size_t r = 0; r < a.chain_ends.size(); ++r) EXPECT_LT((a.chain_ends[r] - b.chain_ends[r]).norm(), kCoincide);
  for (size_t i = 0; i < a.q_a.size(); ++i) EXPECT_NEAR(a.q_a[i], b.q_a[i], kCoincide);
  EXPECT_LT(b.closure_pos, kCoincide);
  EXPECT_NEAR(a.energy, b.energy, kCoincide);
  // at rest it stays there
  for (int i = 0; i < 100; ++i) {
    sim->step();
    cmp.follow();
  }
  sim->observe(a);
  cmp.world().observe(b);
  expect_same_bodies(a, b, kCoincide);
  EXPECT_LT(b.closure_pos, kCoincide);
}

class OdeTrack : public ::testing::TestWithParam<SceneCase> {};
INSTANTIATE_TEST_SUITE_P(Mechanisms, OdeTrack, ::testing::ValuesIn(kTrackScenes), case_name);

TEST_P(OdeTrack, CoincidesWithMinimalModelAtHomeAndRest) { check_home_and_rest(GetParam().file); }

// --- tracking -------------------------------------------------------------------

struct Comparison {
  double dev_max = 0.0;        // largest platform position deviation, m
  double int_abs_a = 0.0;      // integral of |a_P| of the minimal model, m/s
  double ode_closure_max = 0.0;
  double q_dev_max = 0.0;      // largest actuated-coordinate deviation
  double bound(double dt) const { return 0.5 * dt * int_abs_a + ode_closure_max; }
};

Comparison compare(Scene s, double dt, double duration, OdeDrive drive = OdeDrive::Law) {
  s.solver.dt = dt;
  s.duration = duration;
  s.ode.dt = 0.0;
  s.ode.stepper = OdeStepper::World;
  s.ode.drive = drive;
  auto sim = make_simulation(s);
  OdeComparison cmp(*sim);
  Snapshot a, b;
  sim->observe(a);
  Eigen::Vector3d v_prev = a.bodies[0].v;
  Comparison c;
  const long n = std::lround(duration / dt);
  for (long i = 0; i < n; ++i) {
    sim->step();
    cmp.follow();
    sim->observe(a);
    cmp.world().observe(b);
    c.dev_max = std::max(c.dev_max, (a.bodies[0].x - b.bodies[0].x).norm());
    c.int_abs_a += (a.bodies[0].v - v_prev).norm();
    v_prev = a.bodies[0].v;
    c.ode_closure_max = std::max(c.ode_closure_max, b.closure_pos);
    for (size_t k = 0; k < a.q_a.size(); ++k) c.q_dev_max = std::max(c.q_dev_max, std::abs(a.q_a[k] - b.q_a[k]));
  }
  return c;
}

void check_within_bound(const std::string& name) {
  const double dt = 1e-4;
  const Comparison c = compare(load_scene(name), dt, 1.0);
  const double B = c.bound(dt);
  std::printf("%s dt %g: largest platform deviation %.3e m, bound %.3e m (integral |a_P| %.4f m/s, ODE closure %.2e m)\n",
              name.c_str(), dt, c.dev_max, B, c.int_abs_a, c.ode_closure_max);
  EXPECT_LT(B, kBoundCap) << name;
  EXPECT_LT(c.dev_max, B) << name << ": integral |a_P| = " << c.int_abs_a << " m/s";
  EXPECT_LT(c.q_dev_max, B) << name;  // the drive reads the right coordinate with the right sign
  EXPECT_GT(c.dev_max, 0.0);          // two different integrators, not one world twice
}

TEST_P(OdeTrack, StaysWithinDerivedBoundOverOneSecond) { check_within_bound(GetParam().file); }

void check_converges(const std::string& name) {
  const double dts[] = {5e-4, 2e-4, 1e-4};
  double dev[3];
  for (int i = 0; i < 3; ++i) {
    dev[i] = compare(load_scene(name), dts[i], 1.0).dev_max;
    std::printf("%s dt %g: largest platform deviation %.3e m\n", name.c_str(), dts[i], dev[i]);
  }
  EXPECT_LT(dev[1], dev[0]) << name;
  EXPECT_LT(dev[2], dev[1]) << name;
  // first order: dev / dt nearly constant (an exact first-order error gives 1)
  for (int i = 1; i < 3; ++i) {
    const double ratio = (dev[i] / dts[i]) / (dev[0] / dts[0]);
    EXPECT_GT(ratio, 0.7) << name << " dt " << dts[i];
    EXPECT_LT(ratio, 1.4) << name << " dt " << dts[i];
  }
}

TEST_P(OdeTrack, DeviationShrinksWithTimeStep) { check_converges(GetParam().file); }

// --- fast turning in 3D ----------------------------------------------------------
//
// stewart-spin (tests/data/): the Stewart platform coasting without gravity
// from large leg rates, so that the platform and every leg turn fast about
// tilted axes and the gyroscopic (omega x I omega) and Coriolis terms are
// large; also on the variant with the platform's centre of mass off its frame
// origin and full inertias. Without servo or damping nothing pulls the two
// worlds together, so the check is convergence: the ODE world's error is
// first order in dt, e(t; dt) = dt e1(t) + O(dt^2), and the minimal model's
// (RK4) is negligible, so the Richardson combination of two ODE runs,
// 2 x_ode(dt / 2) - x_ode(dt), is a second-order approximation of the exact
// motion. Its distance from the minimal model must be far below the raw
// deviation at dt / 2 (kRichardsonShare): a term missing from the minimal
// model is an error that does not shrink with dt and stays in it. Distances
// are over every body and sample: centre of mass (m) and orientation (rad,
// times 0.5 m, about the platform's radius). Measured over 0.2 s at
// dt = 2e-4 / 1e-4: deviation 6.0e-5 / 3.0e-5 (reference mechanism) and
// 6.9e-5 / 3.4e-5 (variant), Richardson combination 5.1e-7 and 5.4e-7, under
// 2% of the raw deviation.
struct Track {
  std::vector<std::vector<Eigen::Vector3d>> x;  // per sample, every body's centre of mass
  std::vector<std::vector<Eigen::Quaterniond>> q;
};
struct SpinRun {
  Track minimal, ode;
  double w_min = 1e300, w_max = 0.0;  // smallest and largest body angular rate, rad/s
};

// Samples every `every` steps.
SpinRun spin_run(Scene s, double dt, double duration, int every) {
  s.solver.dt = dt;
  s.duration = duration;
  s.ode.dt = 0.0;
  s.ode.stepper = OdeStepper::World;
  auto sim = make_simulation(s);
  OdeComparison cmp(*sim);
  SpinRun run;
  Snapshot a, b;
  auto record = [&](Track& t, const Snapshot& snap) {
    t.x.emplace_back();
    t.q.emplace_back();
    for (const BodyState& body : snap.bodies) {
      t.x.back().push_back(body.x);
      t.q.back().push_back(body.q);
    }
  };
  sim->observe(a);
  cmp.world().observe(b);
  record(run.minimal, a);
  record(run.ode, b);
  const long n = std::lround(duration / dt);
  for (long i = 1; i <= n; ++i) {
    sim->step();
    cmp.follow();
    sim->observe(a);
    cmp.world().observe(b);
    for (const BodyState& body : a.bodies) {
      run.w_min = std::min(run.w_min, body.w.norm());
      run.w_max = std::max(run.w_max, body.w.norm());
    }
    if (i % every == 0) {
      record(run.minimal, a);
      record(run.ode, b);
    }
  }
  return run;
}

// Largest distance over samples and bodies between track a and the combination
// wa * b + wb * c of tracks b and c (positions, m; orientations by the angle of
// the combined quaternion, rad, times `arm` m).
double track_distance(const Track& a, const Track& b, double wb, const Track* c, double wc, double arm) {
  double worst = 0.0;
  for (size_t k = 0; k < a.x.size(); ++k)
    for (size_t i = 0; i < a.x[k].size(); ++i) {
      Eigen::Vector3d x = wb * b.x[k][i];
      Eigen::Vector4d q = wb * b.q[k][i].coeffs();
      if (c) {
        x += wc * c->x[k][i];
        const Eigen::Vector4d qc = c->q[k][i].coeffs();
        q += wc * (qc.dot(q) < 0 ? Eigen::Vector4d(-qc) : qc);
      }
      Eigen::Quaterniond qq(q[3], q[0], q[1], q[2]);
      qq.normalize();
      worst = std::max({worst, (x - a.x[k][i]).norm(), arm * qq.angularDistance(a.q[k][i])});
    }
  return worst;
}

constexpr double kRichardsonShare = 0.1;  // of the raw deviation at dt / 2

void check_spin(const std::string& file) {
  const Scene s = load_scene(file);
  const double dt = 2e-4, duration = s.duration, arm = 0.5;  // arm: about the platform radius
  const SpinRun coarse = spin_run(s, dt, duration, 1), fine = spin_run(s, dt / 2, duration, 2);
  ASSERT_EQ(coarse.ode.x.size(), fine.ode.x.size());
  const double dev_coarse = track_distance(coarse.minimal, coarse.ode, 1.0, nullptr, 0.0, arm);
  const double dev_fine = track_distance(fine.minimal, fine.ode, 1.0, nullptr, 0.0, arm);
  const double minimal_dt = track_distance(fine.minimal, coarse.minimal, 1.0, nullptr, 0.0, arm);
  const double richardson = track_distance(fine.minimal, fine.ode, 2.0, &coarse.ode, -1.0, arm);
  std::printf("%s over %g s: body rates %.2f..%.2f rad/s; largest deviation dt %g: %.3e, dt %g: %.3e; "
              "minimal model dt vs dt/2 %.2e; Richardson 2 x(dt/2) - x(dt) vs minimal %.3e (%.1f%%)\n",
              file.c_str(), duration, fine.w_min, fine.w_max, dt, dev_coarse, dt / 2, dev_fine, minimal_dt,
              richardson, 100.0 * richardson / dev_fine);
  EXPECT_GT(fine.w_min, 0.9) << "every body turns, all the time";
  EXPECT_GT(fine.w_max, 4.0) << "fast";
  EXPECT_LT(minimal_dt, 1e-3 * dev_fine) << "the minimal model's own error is negligible";
  // first order: halving dt halves the deviation
  EXPECT_GT(dev_coarse / dev_fine, 1.7);
  EXPECT_LT(dev_coarse / dev_fine, 2.3);
  EXPECT_LT(richardson, kRichardsonShare * dev_fine) << "an error that does not shrink with dt";
}

TEST(OdeWorld, FastTurningStewartPlatformConvergesToTheMinimalModel) { check_spin(test::data_path("stewart-spin")); }
TEST(OdeWorld, FastTurningOffCentreFullInertiaStewartPlatformConvergesToTheMinimalModel) {
  check_spin(test::data_path("stewart-offset-spin"));
}

TEST(OdeWorld, ReplayHoldsTheMinimalModelsEffortsOverEachControlPeriod) {
  Scene s = test::scene("stewart-track");
  s.solver.dt = 1e-4;
  s.ode.drive = OdeDrive::Replay;
  auto sim = make_simulation(s);
  OdeComparison cmp(*sim);
  Snapshot a, b;
  for (int i = 0; i < 1000; ++i) {
    sim->step();
    cmp.follow();
    if (i % 10 != 0) continue;  // the step that opened a control period
    sim->observe(a);
    cmp.world().observe(b);
    for (size_t k = 0; k < a.tau_a.size(); ++k) EXPECT_EQ(a.tau_a[k], b.tau_a[k]) << "t = " << a.t;
  }
  sim->observe(a);
  cmp.world().observe(b);
  EXPECT_LT((a.bodies[0].x - b.bodies[0].x).norm(), kBoundCap);
}

TEST(OdeWorld, RunsAtItsOwnStepInLockstep) {
  Scene s = test::scene("shoulder-track");
  s.solver.dt = 1e-4;
  s.ode.dt = 5e-5;
  auto sim = make_simulation(s);
  OdeComparison cmp(*sim);
  for (int i = 0; i < 20; ++i) {
    sim->step();
    cmp.follow();
    EXPECT_TRUE(cmp.aligned());
  }
  EXPECT_EQ(cmp.ode_steps(), 40);
  s.ode.dt = 5e-4;  // coarser than the rows: every row must fall on an ODE step
  EXPECT_THROW(check_ode_rows(s, 1, "--ode-dt"), InputError);
  EXPECT_NO_THROW(check_ode_rows(s, 5, "--ode-dt"));
  s.ode.dt = 3e-4;  // does not divide the control period
  EXPECT_THROW(ode_step(s, "--ode-dt"), InputError);
}

// --- loop-closure measure ---------------------------------------------------------

TEST(OdeWorld, DisplacedShoulderBodyGivesItsDisplacementAsClosureViolation) {
  auto sim = make_simulation(test::scene("shoulder-track"));
  OdeComparison cmp(*sim);
  Snapshot s;
  cmp.world().observe(s);
  const int body = 3;  // leg1.proximal: the base hinge and the elbow hinge
  const Eigen::Vector3d d(3e-4, -4e-4, 1.2e-3);
  cmp.world().set_body_pose(body, s.bodies[body].x + d, s.bodies[body].q);
  Snapshot moved;
  cmp.world().observe(moved);
  EXPECT_NEAR(moved.closure_pos, d.norm(), kClosureTol);
  EXPECT_LT(moved.closure_rot, kClosureTol);
}

TEST(OdeWorld, RotatedStewartPlatformGivesTheLargestAnchorMotionAsClosureViolation) {
  auto sim = make_simulation(test::scene("stewart-track"));
  OdeComparison cmp(*sim);
  Snapshot s;
  cmp.world().observe(s);
  const Eigen::AngleAxisd rot(2e-3, Eigen::Vector3d(1, 2, 3).normalized());
  const Eigen::Vector3d x = s.bodies[0].x;
  double expected = 0.0;  // each spherical joint's platform anchor moves by (R - I)(P_i - x)
  for (const Eigen::Vector3d& P : s.chain_ends) expected = std::max(expected, (rot * (P - x) - (P - x)).norm());
  ASSERT_GT(expected, 1e-4);
  cmp.world().set_body_pose(0, x, Eigen::Quaterniond(rot) * s.bodies[0].q);
  Snapshot moved;
  cmp.world().observe(moved);
  EXPECT_NEAR(moved.closure_pos, expected, kClosureTol);
}

TEST(OdeWorld, UpperLegTurnedAboutItsAxisViolatesOnlyTheSlidersOrientation) {
  auto sim = make_simulation(test::scene("stewart-track"));
  OdeComparison cmp(*sim);
  Snapshot s;
  cmp.world().observe(s);
  const int leg = 2, body = 2 + 2 * leg;  // leg2.upper
  const Eigen::Vector3d P = s.chain_ends[leg];
  const Eigen::Vector3d n = (P - s.joints[leg * 6].p).normalized();  // the leg axis, B_i -> P_i
  const double angle = 1e-3;
  const Eigen::AngleAxisd rot(angle, n);
  const Eigen::Vector3d x = s.bodies[body].x;
  cmp.world().set_body_pose(body, P + rot * (x - P), Eigen::Quaterniond(rot) * s.bodies[body].q);
  Snapshot moved;
  cmp.world().observe(moved);
  EXPECT_LT(moved.closure_pos, kClosureTol);  // the axis and the spherical centre stay put
  EXPECT_NEAR(moved.closure_rot, angle, kClosureTol);
}

// --- scene section and command line --------------------------------------------------

// A scratch folder, per process (test runs of several build trees may share
// /tmp), removed afterwards.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("loopsim_ode_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string scene_with_ode(const fs::path& dir, const std::string& ode_section) {
  std::ifstream in(test::scene_path("stewart-track"));
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(ss.str());
  j["mechanism"] = std::string(LOOPSIM_ASSETS) + "/mechanisms/stewart_platform.json";
  j["ode"] = nlohmann::json::parse(ode_section);
  const fs::path p = dir / "scene.json";
  std::ofstream(p) << j.dump(2);
  return p.string();
}

TEST(OdeSettings, SceneSectionSetsEverySetting) {
  const TempDir tmp("settings");
  const fs::path& dir = tmp.path;
  const Scene s = load_scene(scene_with_ode(
      dir, R"({"stepper": "quick", "iterations": 30, "erp": 0.5, "cfm": 1e-9, "dt": 5e-4, "drive": "replay"})"));
  EXPECT_EQ(s.ode.stepper, OdeStepper::Quick);
  EXPECT_EQ(s.ode.iterations, 30);
  EXPECT_EQ(s.ode.erp, 0.5);
  EXPECT_EQ(s.ode.cfm, 1e-9);
  EXPECT_EQ(s.ode.dt, 5e-4);
  EXPECT_EQ(s.ode.drive, OdeDrive::Replay);
  const Scene d = test::scene("stewart-track");  // no section: dWorldStep, ERP 0.2, CFM 1e-10, the model's dt
  EXPECT_EQ(d.ode.stepper, OdeStepper::World);
  EXPECT_EQ(d.ode.erp, 0.2);
  EXPECT_EQ(d.ode.cfm, 1e-10);
  EXPECT_EQ(ode_step(d, "dt"), d.solver.dt);
}

TEST(OdeSettings, BadSectionIsAnInputErrorNamingTheField) {
  const TempDir tmp("bad_settings");
  const fs::path& dir = tmp.path;
  for (const char* bad : {R"({"steper": "quick"})", R"({"stepper": "fast"})", R"({"erp": 1.5})", R"({"cfm": -1})",
                          R"({"iterations": 2.5})", R"({"dt": 0})", R"({"drive": "open"})"}) {
    try {
      load_scene(scene_with_ode(dir, bad));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("ode"), std::string::npos) << e.what();
    }
  }
}

using CliRun = test::ShellResult;
CliRun run(const std::string& args) { return test::shell(std::string(LOOPSIM_BIN) + " " + args); }

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
  return out;
}

TEST(OdeCli, CompareOdeAddsColumnsAndLeavesTheMinimalModelsUntouched) {
  const TempDir tmp("cli");
  const fs::path& dir = tmp.path;
  const std::string scene = test::scene_path("stewart-track");
  // --every 5: with the ODE world both are observed at every step, rows or not
  const CliRun plain = run("simulate " + scene + " --duration 0.02 --every 5 --out " + (dir / "plain.csv").string());
  ASSERT_EQ(plain.code, 0) << plain.out;
  const std::vector<std::string> base = lines(dir / "plain.csv");
  for (const char* drive : {"law", "replay"}) {
    const fs::path out = dir / (std::string(drive) + ".csv");
    const CliRun r = run("simulate " + scene + " --duration 0.02 --every 5 --compare-ode --ode-drive " + drive + " --out " +
                         out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("; ode world dt=0.001"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("largest closure minimal"), std::string::npos) << r.out;
    const std::vector<std::string> rows = lines(out);
    ASSERT_EQ(rows.size(), base.size());
    const std::vector<std::string> head = cells(rows[0]), head0 = cells(base[0]);
    ASSERT_GT(head.size(), head0.size());
    for (const char* col : {"ode.platform.x", "ode.platform.qw", "ode.leg5.upper.wz", "ode.closure_pos", "ode.energy",
                            "dev_pos", "dev_rot"})
      EXPECT_NE(std::find(head.begin(), head.end(), col), head.end()) << col;
    EXPECT_EQ(head.back(), "dev_rot");
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::vector<std::string> c = cells(rows[i]), c0 = cells(base[i]);
      ASSERT_EQ(c.size(), head.size());
      EXPECT_TRUE(std::equal(c0.begin(), c0.end(), c.begin())) << drive << ": row " << i;
    }
  }
}

TEST(OdeCli, OdeOptionsAreChecked) {
  const TempDir tmp("cli_options");
  const std::string scene =
      test::scene_path("stewart-track") + " --duration 0.01 --out " + (tmp.path / "x.csv").string();
  EXPECT_EQ(run("simulate " + scene + " --ode-erp 0.5").code, 2);  // without --compare-ode
  EXPECT_EQ(run("simulate " + scene + " --compare-ode --ode-stepper fast").code, 2);
  EXPECT_EQ(run("simulate " + scene + " --compare-ode --ode-dt 3e-4").code, 2);
  EXPECT_EQ(run("simulate " + scene + " --compare-ode --ode-stepper quick --ode-iterations 20 --ode-erp 0.3 --ode-cfm 1e-9").code, 0);
}

}  // namespace
}  // namespace loopsim
