// The ODE world of a graph mechanism (sim/ode/graph_ode_world.hpp): it starts
// in the general path's closed state, converges to the general path at first
// order as its step halves (dWorldStep is semi-implicit Euler), a wrong body
// in it does not, and `loopsim simulate GRAPH_SCENE --compare-ode` reports it.
//
// The convergence check. The reference is the general path (rk4 with the
// closure projection) at 0.5 ms, whose own error is below 1e-9 rad here. The
// ODE world runs the same start at dt = 4, 2, 1, 0.5 ms over a fixed horizon;
// E(dt) is the largest |q_ode - q_ref| over every joint at every 4 ms. For a
// first-order method E(dt) = c dt + o(dt), so E(dt) / E(dt / 2) tends to 2;
// a wrong mass, COM, axis or effort sign leaves an error that does not shrink
// with dt (the ratio falls towards 1 as E reaches that floor).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "run_loopsim.hpp"
#include "sim/graph_four_bar.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/ode/graph_ode_world.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

namespace fs = std::filesystem;

constexpr double kRoundOff = 1e-12;     // the start: the same bodies in both worlds
constexpr double kRatioLow = 1.6;       // E(dt) / E(dt / 2) of a first-order method: near 2
constexpr double kRatioHigh = 2.4;
constexpr double kFloorRatio = 1.3;     // below it: E no longer halves (a floor)
constexpr double kRefDt = 5e-4;         // the general path's step of the reference
constexpr double kSample = 4e-3;        // compared every 4 ms (a multiple of every ODE step)
constexpr double kHorizon = 0.2;       // s: beyond it the five-bar's error at 4 ms is not yet first order
const std::vector<double> kOdeSteps = {4e-3, 2e-3, 1e-3, 5e-4};
const std::vector<double> kFinerSteps = {2e-3, 1e-3, 5e-4, 2.5e-4};

// A mechanism, its gravity, closed start and held efforts.
struct Case {
  GraphMechanism g;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  Eigen::VectorXd q0, qd0, tau;
};

GraphSimulator simulator(const Case& c, double dt, const Eigen::VectorXd& q_guess,
                         const std::vector<std::pair<int, double>>& rates) {
  GraphSimulator sim(c.g, c.gravity, dt, q_guess);
  sim.set_joint_rates(rates);
  return sim;
}

// A shipped graph scene: its mechanism, gravity, the closed home and start rates.
Case scene_case(const std::string& scene_name) {
  const GraphScene s = load_graph_scene((fs::path(LOOPSIM_ASSETS) / "scenes" / scene_name).string());
  Case c;
  c.g = s.mechanism.mechanism;
  c.gravity = s.gravity;
  std::vector<std::pair<int, double>> given;
  for (const auto& [name, v] : s.initial_rates)
    for (int j = 0; j < c.g.coordinates(); ++j)
      if (c.g.joints[j].name == name) given.emplace_back(j, v);
  GraphSimulator sim = simulator(c, kRefDt, s.mechanism.home, given);
  c.q0 = sim.q();
  c.qd0 = sim.observe().qd;
  c.tau = s.efforts;
  return c;
}

// The in-code four-bar of the graph tests (tests/sim/graph_four_bar.hpp) with
// one of its cuts, started closed at crank angle 1 rad, crank at 3 rad/s.
Case four_bar_case(test::FourBarCut cut) {
  Case c;
  c.g = test::four_bar(cut);
  GraphSimulator sim = simulator(c, kRefDt, test::four_bar_state(cut, 1.0), {{0, 3.0}});
  c.q0 = sim.q();
  c.qd0 = sim.observe().qd;
  c.tau = Eigen::VectorXd::Zero(c.g.coordinates());
  return c;
}

// The same mechanism turned as a whole by a fixed rotation (the ground's
// joint frames and the gravity turned with it): the same joint motion, but no
// joint axis or origin lies along a world axis, so a joint or cut set up in
// the wrong frame shows.
Case tilted(const Case& c) {
  const Eigen::Matrix3d R0 = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
  Case t = c;
  t.g.name += " (tilted)";
  for (GraphJoint& j : t.g.joints)
    if (j.parent == 0) {
      j.origin.p = R0 * j.origin.p;
      j.origin.R = R0 * j.origin.R;
    }
  for (GraphCut& cut : t.g.cuts) {
    if (cut.body_a == 0) cut.frame_a = Pose{R0 * cut.frame_a.R, R0 * cut.frame_a.p};
    if (cut.body_b == 0) cut.frame_b = Pose{R0 * cut.frame_b.R, R0 * cut.frame_b.p};
  }
  t.gravity = R0 * c.gravity;
  return t;
}

// A slider-crank: crank 0.1 m about the ground's z, connecting rod 0.3 m,
// slider on the ground's x axis; a held crank torque and slider force. Either
// the slider is carried by a prismatic tree joint and pinned to the rod by a
// revolute cut, or it hangs from the rod by a revolute tree joint and a
// prismatic cut holds it on the axis (z_a along the world x, no turn).
Case slider_crank_case(bool prismatic_cut = false) {
  using test::at;
  Case c;
  GraphMechanism& g = c.g;
  g.name = prismatic_cut ? "slider-crank (prismatic cut)" : "slider-crank";
  g.bodies.push_back(GraphBody{"ground", 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  g.bodies.push_back(test::rod("crank", 0.6, 0.1, Eigen::Vector3d(0.05, 0.0, 0.0)));
  g.bodies.push_back(test::rod("rod", 0.9, 0.3, Eigen::Vector3d(0.15, 0.01, 0.0)));
  GraphBody slider = test::rod("slider", 1.5, 0.05, Eigen::Vector3d(0.0, 0.02, 0.0));
  slider.inertia = Eigen::Vector3d(3e-4, 4e-4, 5e-4).asDiagonal();
  g.bodies.push_back(slider);
  g.joints.push_back(test::revolute("crank", 0, 1, at(0.0), true));
  g.joints.push_back(test::revolute("rod", 1, 2, at(0.1)));
  const double t = 0.8, x = 0.1 * std::cos(t) + std::sqrt(0.09 - std::pow(0.1 * std::sin(t), 2));
  const double rod = std::atan2(-0.1 * std::sin(t), x - 0.1 * std::cos(t));  // absolute
  Eigen::VectorXd guess(3);
  if (prismatic_cut) {
    g.joints.push_back(test::revolute("slide", 2, 3, at(0.3)));
    Pose along_x;
    along_x.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    g.cuts.push_back(GraphCut{"guide", CutKind::Prismatic, 0, 3, along_x, along_x});
    guess << t, rod - t, -rod;
  } else {
    GraphJoint s;
    s.name = "slide";
    s.type = JointType::Prismatic;
    s.parent = 0;
    s.child = 3;
    s.axis = Eigen::Vector3d::UnitX();  // passive: one freedom, the crank's; its force is held all the same
    g.joints.push_back(s);
    g.cuts.push_back(GraphCut{"pin", CutKind::Revolute, 2, 3, at(0.3), Pose{}});
    guess << t, rod - t, x;
  }
  GraphSimulator sim = simulator(c, kRefDt, guess, {{0, -2.0}});
  c.q0 = sim.q();
  c.qd0 = sim.observe().qd;
  c.tau = Eigen::Vector3d(0.2, 0.0, prismatic_cut ? 0.0 : -1.5);
  return c;
}

// The general path's q every kSample over [0, horizon].
std::vector<Eigen::VectorXd> reference(const Case& c, double horizon) {
  GraphSimulator sim(c.g, c.gravity, kRefDt, c.q0);
  // the rates: every joint's closed rate given (least norm of a closed one is itself)
  std::vector<std::pair<int, double>> rates;
  for (int k = 0; k < sim.data().dof; ++k) rates.emplace_back(sim.data().indep[k], c.qd0[sim.data().indep[k]]);
  sim.set_joint_rates(rates);
  std::vector<Eigen::VectorXd> out{sim.q()};
  const long per_sample = std::lround(kSample / kRefDt), n = std::lround(horizon / kSample);
  for (long i = 0; i < n; ++i) {
    for (long k = 0; k < per_sample; ++k) sim.step(c.tau);
    out.push_back(sim.q());
  }
  return out;
}

// E(dt): the ODE world's largest joint deviation from `ref` (mechanism `g`,
// which may differ from the reference's on purpose).
double ode_error(const Case& c, const GraphMechanism& g, double dt, const std::vector<Eigen::VectorXd>& ref,
                 const OdeSettings& settings = {}) {
  GraphOdeWorld ode(g, c.gravity, c.q0, c.qd0, dt, settings);
  ode.set_efforts(c.tau);
  const long per_sample = std::lround(kSample / dt);
  double worst = (ode.q() - ref[0]).cwiseAbs().maxCoeff();
  for (size_t i = 1; i < ref.size(); ++i) {
    for (long k = 0; k < per_sample; ++k) ode.step();
    worst = std::max(worst, (ode.q() - ref[i]).cwiseAbs().maxCoeff());
  }
  return worst;
}

std::vector<double> ode_errors(const Case& c, const GraphMechanism& g, double horizon,
                               const std::vector<double>& steps = kOdeSteps) {
  const std::vector<Eigen::VectorXd> ref = reference(c, horizon);
  std::vector<double> e;
  for (double dt : steps) e.push_back(ode_error(c, g, dt, ref));
  return e;
}

std::string describe(const std::vector<double>& e, const std::vector<double>& steps = kOdeSteps) {
  std::ostringstream s;
  for (size_t i = 0; i < e.size(); ++i) s << "E(" << steps[i] * 1e3 << " ms) = " << e[i] << "  ";
  return s.str();
}

void expect_first_order(const Case& c, double horizon, const std::vector<double>& steps = kOdeSteps) {
  const std::vector<double> e = ode_errors(c, c.g, horizon, steps);
  for (size_t i = 0; i + 1 < e.size(); ++i) {
    const double ratio = e[i] / e[i + 1];
    EXPECT_GT(ratio, kRatioLow) << c.g.name << ": " << describe(e, steps);
    EXPECT_LT(ratio, kRatioHigh) << c.g.name << ": " << describe(e, steps);
  }
}

void expect_same_start(const Case& c) {
  GraphOdeWorld ode(c.g, c.gravity, c.q0, c.qd0, 1e-3);
  EXPECT_LT((ode.q() - c.q0).cwiseAbs().maxCoeff(), kRoundOff) << c.g.name;
  EXPECT_LT((ode.qd() - c.qd0).cwiseAbs().maxCoeff(), kRoundOff) << c.g.name;
  EXPECT_LT(ode.closure(), kRoundOff) << c.g.name;
}

// --- structure and start ----------------------------------------------------------

TEST(GraphOdeWorld, HasOneBodyPerMovingBodyAndTheJointOfEachCut) {
  {
    GraphOdeWorld ode(scene_case("four-bar-swing.json").g, Eigen::Vector3d::Zero(), scene_case("four-bar-swing.json").q0,
                      Eigen::VectorXd::Zero(3), 1e-3);
    EXPECT_EQ(ode.body_count(), 3);
    EXPECT_EQ(ode.joint_counts().hinge, 3);     // the three tree pins
    EXPECT_EQ(ode.joint_counts().distance, 2);  // the rocker pin, in the plane
    EXPECT_EQ(ode.stand_in_bodies(), 0);
  }
  const Case five = scene_case("five-bar-swing.json");
  const GraphOdeJointCounts five_joints = GraphOdeWorld(five.g, five.gravity, five.q0, five.qd0, 1e-3).joint_counts();
  EXPECT_EQ(five_joints.hinge, 4);
  EXPECT_EQ(five_joints.distance, 2);
  const Case weld = four_bar_case(test::FourBarCut::Weld), point = four_bar_case(test::FourBarCut::Point);
  const Case planar = four_bar_case(test::FourBarCut::Planar3), slider = slider_crank_case();
  GraphOdeWorld w(weld.g, weld.gravity, weld.q0, weld.qd0, 1e-3), p(point.g, point.gravity, point.q0, point.qd0, 1e-3);
  GraphOdeWorld pl(planar.g, planar.gravity, planar.q0, planar.qd0, 1e-3);
  GraphOdeWorld s(slider.g, slider.gravity, slider.q0, slider.qd0, 1e-3);
  EXPECT_EQ(w.joint_counts().fixed, 1);
  EXPECT_EQ(w.stand_in_bodies(), 1);  // the massless stub
  EXPECT_EQ(pl.joint_counts().fixed, 1);
  EXPECT_EQ(p.joint_counts().ball, 1);
  EXPECT_EQ(s.joint_counts().slider, 1);
  EXPECT_EQ(s.joint_counts().hinge, 2);     // crank and rod
  EXPECT_EQ(s.joint_counts().distance, 2);  // the pin, in the plane
  const Case guided = slider_crank_case(true);
  const GraphOdeJointCounts n = GraphOdeWorld(guided.g, guided.gravity, guided.q0, guided.qd0, 1e-3).joint_counts();
  EXPECT_EQ(n.hinge, 3);
  EXPECT_EQ(n.slider, 1);
  const Case t3 = scene_case("t3-arm-turn.json");
  const GraphOdeJointCounts arm = GraphOdeWorld(t3.g, t3.gravity, t3.q0, t3.qd0, 1e-3).joint_counts();
  EXPECT_EQ(arm.hinge, 8);     // every tree joint
  EXPECT_EQ(arm.distance, 2);  // the parallelogram's pin, in its plane
}

// Revolutes in a row through massless crosses, their axes through one point,
// are one ODE joint between the bodies with mass: no cross is an ODE body.
TEST(GraphOdeWorld, MasslessCrossesBecomeOneUniversalOrBallJoint) {
  const Case delta = scene_case("delta-sway.json"), ruu = scene_case("ruu-sway.json");
  const GraphOdeWorld d(delta.g, delta.gravity, delta.q0, delta.qd0, 1e-3);
  EXPECT_EQ(d.body_count(), 10);  // arms, rods, platform
  EXPECT_EQ(d.stand_in_bodies(), 0);
  EXPECT_EQ(d.joint_counts().hinge, 3);      // the motors
  EXPECT_EQ(d.joint_counts().universal, 6);  // a rod's two revolutes at its arm
  EXPECT_EQ(d.joint_counts().ball, 6);       // the platform's three revolutes and the five point cuts
  const GraphOdeWorld r(ruu.g, ruu.gravity, ruu.q0, ruu.qd0, 1e-3);
  EXPECT_EQ(r.body_count(), 7);
  EXPECT_EQ(r.stand_in_bodies(), 0);
  EXPECT_EQ(r.joint_counts().hinge, 3);
  EXPECT_EQ(r.joint_counts().universal, 6);  // four of pairs of tree revolutes, two cuts
}

TEST(GraphOdeWorld, StartsInTheGeneralPathsClosedStateToRoundOff) {
  expect_same_start(scene_case("four-bar-swing.json"));
  expect_same_start(scene_case("five-bar-swing.json"));
  for (test::FourBarCut cut : {test::FourBarCut::Planar3, test::FourBarCut::Weld, test::FourBarCut::Point})
    expect_same_start(four_bar_case(cut));
  expect_same_start(slider_crank_case());
  expect_same_start(tilted(slider_crank_case()));
  expect_same_start(tilted(slider_crank_case(true)));
  expect_same_start(tilted(scene_case("five-bar-swing.json")));
  // the crosses' angles recovered from the bodies with mass
  expect_same_start(scene_case("delta-sway.json"));
  expect_same_start(tilted(scene_case("delta-sway.json")));
  expect_same_start(scene_case("ruu-sway.json"));
  expect_same_start(scene_case("t3-arm-turn.json"));
}

TEST(GraphOdeWorld, ReadsAHingeAngleAcrossPiWithoutAJump) {
  // the four-bar's crank turning at 4 rad/s through +-pi (it starts near 1 rad)
  const Case c = scene_case("four-bar-swing.json");
  GraphOdeWorld ode(c.g, Eigen::Vector3d::Zero(), c.q0, c.qd0, 1e-3);
  double last = ode.q()[0], largest_step = 0.0;
  for (int i = 0; i < 1500 && ode.q()[0] < 4.0; ++i) {
    ode.step();
    largest_step = std::max(largest_step, std::abs(ode.q()[0] - last));
    last = ode.q()[0];
  }
  EXPECT_GT(last, 4.0);              // past pi, not wrapped back to -pi
  EXPECT_LT(largest_step, 0.05);     // about 4 rad/s x 1 ms
}

// --- convergence ------------------------------------------------------------------

TEST(GraphOdeWorld, FourBarConvergesAtFirstOrder) {
  expect_first_order(scene_case("four-bar-swing.json"), kHorizon);
  expect_first_order(tilted(scene_case("four-bar-swing.json")), kHorizon);
}

TEST(GraphOdeWorld, FiveBarConvergesAtFirstOrder) {
  expect_first_order(scene_case("five-bar-swing.json"), kHorizon);
  expect_first_order(tilted(scene_case("five-bar-swing.json")), kHorizon);
}

// The shipped examples (graph format) from their scenes' starts, under their
// held efforts and gravity: every halving of ODE's step takes at least
// kRatioLow off the error down to 0.25 ms (first order or better, no floor).
// Near-static scenes converge faster than first order (ratios near 4): the
// first-order term of ODE's error scales with the accelerations. The T3 arm's
// first-order term and a second-order one of the other sign are equal near a
// 1 ms step, so E(0.5 ms) / E(0.25 ms) is 1.3 there; it is checked down to
// 0.5 ms and from 0.25 ms to 62.5 us (ratios 5.2, 5.8, 2.0; 1.7, 1.85).
TEST(GraphOdeWorld, TheShippedExamplesConvergeWithoutAFloor) {
  const std::vector<double> down_to_quarter = {4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4};
  const std::vector<std::pair<const char*, std::vector<double>>> examples = {
      {"hexapod-rss-sway.json", down_to_quarter}, {"knee-leg-swing.json", down_to_quarter},
      {"rrr-redundant-push.json", down_to_quarter}, {"delta-sway.json", down_to_quarter},
      {"ruu-sway.json", down_to_quarter},          {"t3-arm-turn.json", kOdeSteps},
      {"t3-arm-turn.json", {2.5e-4, 1.25e-4, 6.25e-5}}};
  for (const auto& [scene, steps] : examples) {
    SCOPED_TRACE(scene);
    const Case c = scene_case(scene);
    const std::vector<double> e = ode_errors(c, c.g, kHorizon, steps);
    for (size_t i = 0; i + 1 < e.size(); ++i) EXPECT_GT(e[i] / e[i + 1], kRatioLow) << describe(e, steps);
  }
}

// The T3 arm's parallelogram is a planar loop: its revolute cut's three rows
// out of the plane are redundant. Given to ODE as a hinge, they make the
// direct solver's answer depend on CFM (the drift out of the plane is held
// by near-dependent rows): at 4 ms the error is then 3.2e-4 rad with CFM
// 1e-10 and 6.9e-2 with 1e-13. As a pin in the plane it does not depend on
// CFM (8.4e-5 with either).
TEST(GraphOdeWorld, APlanarLoopsRevoluteCutGivesOdeNoRedundantRows) {
  const Case c = scene_case("t3-arm-turn.json");
  const std::vector<Eigen::VectorXd> ref = reference(c, kHorizon);
  OdeSettings stiff;
  stiff.cfm = 1e-13;
  const double e_default = ode_error(c, c.g, 4e-3, ref), e_stiff = ode_error(c, c.g, 4e-3, ref, stiff);
  EXPECT_NEAR(e_stiff / e_default, 1.0, 0.05) << e_default << " " << e_stiff;
}

TEST(GraphOdeWorld, EveryCutOfTheFourBarConvergesAtFirstOrder) {
  for (test::FourBarCut cut : {test::FourBarCut::Planar3, test::FourBarCut::Weld, test::FourBarCut::Point})
    expect_first_order(tilted(four_bar_case(cut)), kHorizon);
}

// Its error has a second-order part of the other sign, which hides the first
// order at 4 ms (E(4) / E(2) = 1.27 over 0.2 s): steps from 2 ms, over 0.1 s.
TEST(GraphOdeWorld, SliderCrankWithHeldEffortsConvergesAtFirstOrder) {
  expect_first_order(tilted(slider_crank_case()), 0.1, kFinerSteps);
  expect_first_order(tilted(slider_crank_case(true)), 0.1, kFinerSteps);
}

// The check above can fail: an ODE world whose body is not the general
// path's leaves an error that no step removes.
TEST(GraphOdeWorld, AWrongBodyLeavesAnErrorThatDoesNotHalve) {
  const Case c = scene_case("four-bar-swing.json");
  GraphMechanism wrong = c.g;
  wrong.bodies[2].com.y() += 0.01;  // the coupler's COM 1 cm off its line
  const std::vector<double> e = ode_errors(c, wrong, kHorizon);
  EXPECT_LT(e[2] / e[3], kFloorRatio) << describe(e);
}

// --- refusals -----------------------------------------------------------------------

TEST(GraphOdeWorld, APlanarCutOfAMechanismThatIsNotPlanarIsRefusedByName) {
  Case c = four_bar_case(test::FourBarCut::Planar3);
  c.g.joints[1].axis = Eigen::Vector3d(0.0, 0.6, 0.8);  // the coupler pin tilted: the loop leaves the plane
  try {
    GraphOdeWorld ode(c.g, c.gravity, c.q0, c.qd0, 1e-3);
    FAIL() << "built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cuts[0] (weld, planar)"), std::string::npos) << e.what();
  }
}

// --- loopsim simulate --compare-ode --------------------------------------------------

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string c; std::getline(s, c, ',');) out.push_back(c);
  return out;
}

TEST(GraphOdeCompare, SimulateAddsTheOdeColumnsAndTheDeviation) {
  test::ScratchDir d("graph_compare_ode");
  const std::string scene = (fs::path(LOOPSIM_ASSETS) / "scenes/four-bar-swing.json").string();
  const std::string csv = (d.path() / "out.csv").string(), plain = (d.path() / "plain.csv").string();
  const test::RunResult r =
      test::run_loopsim({"simulate", scene, "--duration", "0.2", "--every", "10", "--compare-ode", "--out", csv}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("; ode world dt=0.001 erp=0.2 cfm=1e-10:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("joint deviation final"), std::string::npos) << r.out;
  ASSERT_EQ(test::run_loopsim({"simulate", scene, "--duration", "0.2", "--every", "10", "--out", plain}, d.path()).code, 0);

  std::ifstream in(csv), in_plain(plain);
  std::string line, line_plain;
  std::getline(in, line);
  std::getline(in_plain, line_plain);
  const std::vector<std::string> header = split(line);
  const size_t n_plain = split(line_plain).size();
  ASSERT_EQ(header.size(), n_plain + 5);  // ode.<3 joints>, ode.closure, dev_q
  EXPECT_EQ(header[n_plain], "ode.crank.pin");
  EXPECT_EQ(header.back(), "dev_q");
  int rows = 0;
  while (std::getline(in, line) && std::getline(in_plain, line_plain)) {
    const std::vector<std::string> cells = split(line), plain_cells = split(line_plain);
    ASSERT_EQ(cells.size(), header.size());
    for (size_t k = 0; k < n_plain; ++k) EXPECT_EQ(cells[k], plain_cells[k]) << "the general path's own columns";
    double dev = 0.0;
    for (size_t k = 0; k < 3; ++k) dev = std::max(dev, std::abs(std::stod(cells[1 + k]) - std::stod(cells[n_plain + k])));
    EXPECT_DOUBLE_EQ(std::stod(cells.back()), dev);
    if (rows == 0) {
      EXPECT_LT(dev, kRoundOff);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 21);
  d.remove();
}

TEST(GraphOdeCompare, OdeFlagsAreCheckedByName) {
  test::ScratchDir d("graph_compare_ode_flags");
  const std::string scene = (fs::path(LOOPSIM_ASSETS) / "scenes/four-bar-swing.json").string();
  const std::string csv = (d.path() / "out.csv").string();
  auto refused = [&](std::vector<std::string> args, const std::string& what) {
    args.insert(args.begin(), {"simulate", scene, "--duration", "0.01", "--out", csv});
    const test::RunResult r = test::run_loopsim(args, d.path());
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  refused({"--ode-erp", "0.5"}, "need --compare-ode");
  refused({"--compare-ode", "--ode-dt", "3e-4"}, "--ode-dt");
  refused({"--compare-ode", "--ode-stepper", "fast"}, "--ode-stepper");
  const test::RunResult ok = test::run_loopsim(
      {"simulate", scene, "--duration", "0.01", "--out", csv, "--compare-ode", "--ode-dt", "5e-4", "--ode-stepper", "quick"},
      d.path());
  EXPECT_EQ(ok.code, 0) << ok.out << ok.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim
