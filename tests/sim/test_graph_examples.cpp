// The shipped graph examples (assets/mechanisms/; docs/mechanisms.md, "Six
// spatial and planar graph examples"), each loaded from its file: it
// assembles from its homes with the degrees of freedom of its structure and
// the redundant closure rows of its planar loops; it coasts without gravity
// keeping its energy and its loops (a Delta's and a 3-RUU's platform only
// translating); its tree terms agree with its bodies' motion and energy; its
// forward dynamics agree with Lagrange multipliers in every tree coordinate;
// inverse and forward dynamics invert each other; the efforts that hold it
// at rest are the gradient of its potential through the loop closure. And
// two of them: a hexapod rod spins alone, the T3 parallelogram holds the
// forearm's direction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "graph_lagrange.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {
namespace {

constexpr double kClosure = 1e-12;    // m or rad, every row of Phi
constexpr double kAgreement = 1e-9;   // relative, against the Lagrange-multiplier solve
constexpr double kRoundTrip = 1e-9;   // relative, inverse then forward dynamics
constexpr double kGradient = 1e-6;    // relative, holding efforts against dV/dq_a
constexpr double kCoastDt = 1e-3;     // s, rk4
constexpr int kCoastSteps = 1000;     // 1 s
constexpr int kRk45Steps = 300;      // 0.3 s, rk45

struct Example {
  const char* name;  // the test's suffix
  const char* file;  // in assets/mechanisms/
  int joints, loops, actuated, dof;
  std::vector<std::string> redundant;  // rows named "loop.row", as `loopsim inspect` names them
  Eigen::Vector3d gravity;             // for the dynamics and the holding efforts (in the plane of a planar one)
  double coast_rate;   // rad/s or m/s, the scale of the coasting start's independent rates
  // The coasting energy drift's bound, relative to the kinetic energy: RK4's
  // error at dt = 1 ms over 1 s, about 1e-14 (2e-9 for the hexapod), with a margin.
  double drift_bound;
  const char* platform;                // a body that only translates (Delta, 3-RUU), or nullptr
};

const Eigen::Vector3d kDown(0.0, 0.0, -9.81);

std::vector<std::string> planar_pin(const std::string& loop) {
  return {loop + ".z", loop + ".x_a.z_b", loop + ".y_a.z_b"};  // the pin's rows out of the plane
}

const std::vector<Example>& examples() {
  static const std::vector<Example> all = [] {
    std::vector<std::string> rrr = planar_pin("leg1.wrist"), rrr2 = planar_pin("leg2.wrist");
    rrr.insert(rrr.end(), rrr2.begin(), rrr2.end());
    return std::vector<Example>{
        {"Delta", "delta.json", 18, 5, 3, 3, {}, kDown, 0.5, 1e-12, "platform"},
        {"Translational3Ruu", "translational_3ruu.json", 11, 2, 3, 3, {}, kDown, 0.5, 1e-12, "platform"},
        {"Hexapod6Rss", "hexapod_6rss.json", 27, 5, 6, 12, {}, kDown, 0.5, 1e-8, nullptr},
        {"T3Arm", "t3_arm.json", 8, 1, 6, 6, planar_pin("elbow.pin"), kDown, 0.5, 1e-12, nullptr},
        {"KneeLeg", "knee_leg.json", 4, 1, 2, 2, planar_pin("knee.rod.pin"), kDown, 0.5, 1e-12, nullptr},
        {"Planar3RrrRedundant", "planar_3rrr_redundant.json", 7, 2, 4, 3, rrr, Eigen::Vector3d(0.0, -9.81, 0.0), 0.5,
         1e-12, nullptr},
    };
  }();
  return all;
}

std::string path_of(const Example& e) { return std::string(LOOPSIM_ASSETS) + "/mechanisms/" + e.file; }

std::string row_name(const GraphMechanism& g, int r) {
  for (const GraphCut& c : g.cuts) {
    if (r < cut_rows(c.kind)) return c.name + "." + cut_row_name(c.kind, r);
    r -= cut_rows(c.kind);
  }
  return "?";
}

int body_index(const GraphMechanism& g, const std::string& name) {
  for (size_t b = 0; b < g.bodies.size(); ++b)
    if (g.bodies[b].name == name) return static_cast<int>(b);
  ADD_FAILURE() << "no body " << name;
  return 0;
}

double max_abs(const Eigen::VectorXd& x) { return x.size() ? x.cwiseAbs().maxCoeff() : 0.0; }

// The example's mechanism, its home, and its workspace assembled there:
// rank, partition and the loops closed from the homes, the independent
// joints held.
struct Loaded {
  GraphMechanism g;
  Eigen::VectorXd home, q;
  GraphData d;
  GraphClosureResult assembly;
  explicit Loaded(const Example& e) {
    GraphFile f = load_graph_file(path_of(e));
    g = f.mechanism;
    home = f.home;
    d = make_graph_data(g);
    q = home;
    graph_positions(g, d, q);
    graph_constraints(g, d, false);
    graph_constraint_rank(d);
    graph_partition(g, d);
    assembly = graph_close_loops(g, d, q);
    graph_constraint_rank(d);
  }
  // A closed pose near home: the independent joints moved by up to `spread`
  // (rad or m), the dependent ones closed by Newton.
  Eigen::VectorXd closed_near_home(std::mt19937& rng, double spread) {
    std::uniform_real_distribution<double> u(-spread, spread);
    Eigen::VectorXd x = q;
    for (int j : d.indep) x[j] += u(rng);
    const GraphClosureResult r = graph_close_loops(g, d, x);
    EXPECT_TRUE(r.converged) << "residual " << r.residual;
    return x;
  }
  // Efforts on the actuated joints, uniform in [-scale, scale]; the passive joints are free.
  Eigen::VectorXd actuator_efforts(std::mt19937& rng, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(d.n);
    for (int j = 0; j < d.n; ++j)
      if (g.joints[j].actuated) tau[j] = u(rng);
    return tau;
  }
};

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
}

class GraphExample : public ::testing::TestWithParam<Example> {};

TEST_P(GraphExample, AssemblesFromItsHomesWithItsDegreesOfFreedom) {
  const Example& e = GetParam();
  GraphFile f = load_graph_file(path_of(e));
  EXPECT_EQ(f.mechanism.coordinates(), e.joints);
  EXPECT_EQ(static_cast<int>(f.mechanism.cuts.size()), e.loops);
  EXPECT_EQ(std::count_if(f.mechanism.joints.begin(), f.mechanism.joints.end(),
                          [](const GraphJoint& j) { return j.actuated; }),
            e.actuated);
  Loaded m(e);
  ASSERT_TRUE(m.assembly.converged);
  EXPECT_LT(m.assembly.residual, kClosure);
  EXPECT_EQ(m.d.dof, e.dof) << "rank " << m.d.rank << " of " << m.d.m;
  EXPECT_EQ(m.d.rank, m.d.m - static_cast<int>(e.redundant.size()));
  std::vector<std::string> redundant;
  for (int r : m.d.redundant_rows) redundant.push_back(row_name(m.g, r));
  EXPECT_EQ(redundant, e.redundant);
  // The freedoms are those of the structure, not of the home pose: the same
  // at closed poses around it.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    m.closed_near_home(rng, 0.2);
    graph_constraint_rank(m.d);
    EXPECT_EQ(m.d.dof, e.dof) << "trial " << trial;
  }
  std::printf("%s: %d joints, %d loops, %d closure rows, rank %d, %d DOF, assembled to %.2g\n", e.name, m.d.n,
              e.loops, m.d.m, m.d.rank, e.dof, m.assembly.residual);
}

// Gravity off, started from nonzero independent rates: RK4 with the
// projection keeps the kinetic energy and every loop.
TEST_P(GraphExample, CoastsKeepingItsEnergyAndItsLoops) {
  const Example& e = GetParam();
  Loaded m(e);
  GraphSimulator sim(m.g, Eigen::Vector3d::Zero(), kCoastDt, m.home);
  std::mt19937 rng(5);
  sim.set_independent_rates(random_vector(rng, sim.data().dof, e.coast_rate));
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.d.n);
  const GraphSimulator::Observation start = sim.observe();
  ASSERT_GT(start.kinetic, 1e-4) << "J: it must move";
  const int platform = e.platform ? body_index(m.g, e.platform) : -1;
  double drift = 0.0, closure = start.closure, turn = 0.0, travel = 0.0;
  const Eigen::VectorXd q0 = sim.q();
  for (int step = 0; step < kCoastSteps; ++step) {
    sim.step(tau);
    const GraphSimulator::Observation o = sim.observe();
    drift = std::max(drift, std::abs(o.energy - start.energy));
    closure = std::max(closure, o.closure);
    if (platform > 0) turn = std::max(turn, (sim.data().R[platform] - Eigen::Matrix3d::Identity()).norm());
    travel = std::max(travel, max_abs(sim.q() - q0));
  }
  std::printf("%s: coasting 1 s, kinetic energy %.4g J, drift %.3g J (relative %.3g), largest closure %.2g, "
              "joints travel up to %.3g, platform turned %.2g, partition switches %ld\n",
              e.name, start.kinetic, drift, drift / start.kinetic, closure, travel, turn, sim.partition_switches());
  EXPECT_LT(drift / start.kinetic, e.drift_bound);
  EXPECT_LT(closure, kClosure);
  EXPECT_GT(travel, 0.1) << "rad or m: it must move visibly";
  if (platform > 0) {
    EXPECT_LT(turn, 1e-10) << "the platform only translates";
  }
}

// Coasting at rk45 tol 1e-10 (gravity off) the energy holds to 1e-10 of the
// kinetic energy, the worst of the reference mechanisms' rk45 runs at a
// looser tol 1e-9 being 2.3e-10 (docs/accuracy.md), and the loops to 1e-12.
TEST_P(GraphExample, CoastsAtRk45KeepingItsEnergyToTheTolerance) {
  const Example& e = GetParam();
  Loaded m(e);
  GraphSimulator sim(m.g, Eigen::Vector3d::Zero(), kCoastDt, m.home);
  sim.use_rk45(1e-10);
  std::mt19937 rng(5);
  sim.set_independent_rates(random_vector(rng, sim.data().dof, e.coast_rate));
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.d.n);
  const GraphSimulator::Observation start = sim.observe();
  double drift = 0.0, closure = start.closure;
  for (int step = 0; step < kRk45Steps; ++step) {
    sim.step(tau);
    const GraphSimulator::Observation o = sim.observe();
    drift = std::max(drift, std::abs(o.energy - start.energy));
    closure = std::max(closure, o.closure);
  }
  std::printf("%s: coasting %.1f s at rk45 tol 1e-10, energy drift relative %.3g, largest closure %.2g, %ld steps "
              "taken\n", e.name, kRk45Steps * kCoastDt, drift / start.kinetic, closure, sim.rk45_accepted());
  EXPECT_LT(drift / start.kinetic, 1e-10);
  EXPECT_LT(closure, kClosure);
}

// Against an independent reference: Lagrange multipliers in all joint
// coordinates (graph_lagrange.hpp: RK4 at 0.025 ms, positions and rates
// projected) from the same closed start under the example's gravity, the
// general path at rk45 tol 1e-12 puts every joint within 1e-8 rad or m and
// every body's centre of mass within 1e-8 m of it over 0.3 s.
TEST_P(GraphExample, Rk45AgreesWithLagrangeMultipliersInAllCoordinates) {
  const Example& e = GetParam();
  Loaded m(e);
  GraphSimulator sim(m.g, e.gravity, 1e-3, m.home);
  sim.use_rk45(1e-12);
  std::mt19937 rng(11);
  sim.set_independent_rates(random_vector(rng, sim.data().dof, e.coast_rate));
  test::LagrangeReference ref{m.g, make_graph_data(m.g), e.gravity, sim.q(), sim.rates()};
  GraphData pose = make_graph_data(m.g);
  auto com = [&](const Eigen::VectorXd& q, int b) {
    graph_positions(m.g, pose, q);
    return Eigen::Vector3d(pose.p[b] + pose.R[b] * m.g.bodies[b].com);
  };
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.d.n);
  double joints = 0.0, bodies = 0.0, travel = 0.0;
  const Eigen::VectorXd q0 = sim.q();
  for (int k = 0; k < 300; ++k) {
    sim.step(tau);
    for (int s = 0; s < 40; ++s) ref.step(2.5e-5);
    joints = std::max(joints, max_abs(sim.q() - ref.q));
    travel = std::max(travel, max_abs(sim.q() - q0));
    for (int b = 1; b < static_cast<int>(m.g.bodies.size()); ++b)
      bodies = std::max(bodies, (com(sim.q(), b) - com(ref.q, b)).norm());
  }
  std::printf("%s: 0.3 s at rk45 1e-12 against Lagrange multipliers (RK4 0.025 ms, projected): joints %.3g rad or m, "
              "centres of mass %.3g m, joints travel up to %.3g\n", e.name, joints, bodies, travel);
  EXPECT_LT(joints, 1e-8) << "rad or m";
  EXPECT_LT(bodies, 1e-8) << "m";
  EXPECT_GT(travel, 0.02) << "it must move";
}

// The tree terms that the Lagrange-multiplier reference below takes from the
// workspace, against the bodies' own motion, at closed poses and arbitrary
// tree rates qd:
//   0.5 qd^T M qd = sum_k 0.5 m_k |v_k|^2 + 0.5 w_k^T R_k I_k R_k^T w_k, with
//     v_k, w_k by central differences of body k's pose along qd;
//   C without gravity = Mdot qd - 0.5 d(qd^T M qd)/dq (Lagrange's equations),
//     M differenced along qd and along each coordinate;
//   C at rest with gravity = dV/dq, V differenced along each coordinate.
TEST_P(GraphExample, TreeTermsAgreeWithTheBodiesMotionAndEnergy) {
  const Example& e = GetParam();
  Loaded m(e);
  GraphData& d = m.d;
  const GraphMechanism& g = m.g;
  std::mt19937 rng(3);
  const double h = 1e-5;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.n);
  double worst_ke = 0.0, worst_c = 0.0, worst_v = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = m.closed_near_home(rng, 0.2), qd = random_vector(rng, d.n, 1.0);
    auto mass_matrix = [&](const Eigen::VectorXd& x) {
      graph_positions(g, d, x);
      graph_mass_matrix(g, d);
      return Eigen::MatrixXd(d.M);
    };
    // Kinetic energy from the bodies' velocities.
    graph_positions(g, d, q + h * qd);
    const std::vector<Eigen::Matrix3d> R_plus = d.R;
    const std::vector<Eigen::Vector3d> p_plus = d.p;
    graph_positions(g, d, q - h * qd);
    const std::vector<Eigen::Matrix3d> R_minus = d.R;
    const std::vector<Eigen::Vector3d> p_minus = d.p;
    graph_positions(g, d, q);
    double ke = 0.0;
    for (int k = 1; k < d.nb; ++k) {
      const GraphBody& b = g.bodies[k];
      const Eigen::Matrix3d W = (R_plus[k] - R_minus[k]) / (2 * h) * d.R[k].transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      const Eigen::Vector3d v = (p_plus[k] + R_plus[k] * b.com - p_minus[k] - R_minus[k] * b.com) / (2 * h);
      ke += 0.5 * b.mass * v.squaredNorm() + 0.5 * w.dot(d.R[k] * b.inertia * d.R[k].transpose() * w);
    }
    const Eigen::MatrixXd M = mass_matrix(q);
    const double ke_tree = 0.5 * qd.dot(M * qd);
    worst_ke = std::max(worst_ke, std::abs(ke_tree - ke) / ke);
    EXPECT_LT(std::abs(ke_tree - ke), 1e-7 * ke) << "trial " << trial << ": " << ke_tree << " J against " << ke;
    // Velocity-product forces from the mass matrix.
    const Eigen::MatrixXd Mdot = (mass_matrix(q + h * qd) - mass_matrix(q - h * qd)) / (2 * h);
    Eigen::VectorXd coriolis = Mdot * qd, gravity_force(d.n);
    for (int i = 0; i < d.n; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      coriolis[i] -= 0.5 * qd.dot((mass_matrix(qp) - mass_matrix(qm)) * qd) / (2 * h);
      gravity_force[i] =
          (graph_energy(g, d, e.gravity, qp, zero) - graph_energy(g, d, e.gravity, qm, zero)) / (2 * h);
    }
    graph_positions(g, d, q);
    graph_velocities(g, d, qd);
    graph_bias_forces(g, d, Eigen::Vector3d::Zero());
    const double c_err = max_abs(d.C - coriolis) / std::max(1e-3, max_abs(coriolis));
    worst_c = std::max(worst_c, c_err);
    EXPECT_LT(c_err, 1e-6) << "trial " << trial << "\n" << d.C.transpose() << "\n" << coriolis.transpose();
    graph_positions(g, d, q);
    graph_velocities(g, d, zero);
    graph_bias_forces(g, d, e.gravity);
    const double v_err = max_abs(d.C - gravity_force) / max_abs(gravity_force);
    worst_v = std::max(worst_v, v_err);
    EXPECT_LT(v_err, 1e-6) << "trial " << trial << "\n" << d.C.transpose() << "\n" << gravity_force.transpose();
  }
  std::printf("%s: tree terms against the bodies' motion, largest relative differences: kinetic energy %.3g, "
              "velocity-product forces %.3g, gravity forces %.3g\n", e.name, worst_ke, worst_c, worst_v);
}

TEST_P(GraphExample, ForwardDynamicsAgreeWithLagrangeMultipliers) {
  const Example& e = GetParam();
  Loaded m(e);
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::VectorXd q = m.closed_near_home(rng, 0.2);
    const Eigen::VectorXd qd_a = random_vector(rng, m.d.dof, 1.0);
    const Eigen::VectorXd tau = m.actuator_efforts(rng, 2.0);
    graph_forward_dynamics(m.g, m.d, e.gravity, q, qd_a, tau);
    const Eigen::VectorXd reference = test::lagrange_accelerations(m.d, tau);
    const double err = max_abs(m.d.qdd - reference) / std::max(1.0, max_abs(reference));
    worst = std::max(worst, err);
    EXPECT_LT(err, kAgreement) << "trial " << trial << "\n" << m.d.qdd.transpose() << "\n" << reference.transpose();
  }
  std::printf("%s: qdd against Lagrange multipliers, largest relative difference %.3g\n", e.name, worst);
}

TEST_P(GraphExample, InverseThenForwardDynamicsRoundTrip) {
  const Example& e = GetParam();
  Loaded m(e);
  std::mt19937 rng(9);
  double worst = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = m.closed_near_home(rng, 0.2);
    const Eigen::VectorXd qd_a = random_vector(rng, m.d.dof, 1.0), qdd_a = random_vector(rng, m.d.dof, 3.0);
    const Eigen::VectorXd T_a = graph_inverse_dynamics(m.g, m.d, e.gravity, q, qd_a, qdd_a);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.d.n);
    for (int i = 0; i < m.d.dof; ++i) tau[m.d.indep[i]] = T_a[i];  // G's rows at the independent joints are 1
    graph_forward_dynamics(m.g, m.d, e.gravity, q, qd_a, tau);
    const double err = max_abs(m.d.qdd_a - qdd_a) / max_abs(qdd_a);
    worst = std::max(worst, err);
    EXPECT_LT(err, kRoundTrip) << "trial " << trial;
  }
  std::printf("%s: inverse then forward dynamics, largest relative difference %.3g\n", e.name, worst);
}

// At rest, T_a = C_a = dV/dq_a: the potential V by central differences of
// each independent joint, the dependent ones closed by graph_close_loops.
TEST_P(GraphExample, HoldingEffortsAreTheGradientOfThePotential) {
  const Example& e = GetParam();
  Loaded m(e);
  std::mt19937 rng(13);
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(m.d.dof);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? m.q : m.closed_near_home(rng, 0.2);
    const Eigen::VectorXd hold = graph_inverse_dynamics(m.g, m.d, e.gravity, q, rest, rest);
    Eigen::VectorXd grad(m.d.dof);
    const double h = 1e-5;
    for (int i = 0; i < m.d.dof; ++i) {
      double V[2];
      for (int s = 0; s < 2; ++s) {
        Eigen::VectorXd x = q;
        x[m.d.indep[i]] += s ? -h : h;
        const GraphClosureResult r = graph_close_loops(m.g, m.d, x);
        ASSERT_TRUE(r.converged) << "joint " << m.g.joints[m.d.indep[i]].name;
        V[s] = graph_energy(m.g, m.d, e.gravity, x, Eigen::VectorXd::Zero(m.d.n));
      }
      grad[i] = (V[0] - V[1]) / (2 * h);
    }
    const double scale = max_abs(hold);
    ASSERT_GT(scale, 1e-2) << "N m or N: gravity must load it";
    EXPECT_LT(max_abs(hold - grad), kGradient * scale) << "trial " << trial << "\n"
                                                        << hold.transpose() << "\n" << grad.transpose();
    if (trial == 0) {
      std::printf("%s: holding efforts at home (N m or N):", e.name);
      for (int i = 0; i < m.d.dof; ++i) std::printf(" %s=%.6g", m.g.joints[m.d.indep[i]].name.c_str(), hold[i]);
      std::printf("; largest difference to dV/dq_a %.3g\n", max_abs(hold - grad));
    }
  }
}

int joint_index(const GraphMechanism& g, const std::string& name) {
  for (int j = 0; j < g.coordinates(); ++j)
    if (g.joints[j].name == name) return j;
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

// A rod of the hexapod spinning alone is a motion of the closed mechanism:
// given only its spin rate, the least-norm closed rates move nothing else,
// and the kinetic energy is the rod's axial one, 0.5 (m r^2 / 2) w^2 with
// m = 0.08 kg, r = 0.005 m.
TEST(GraphExamples, AHexapodRodSpinsAloneWithItsAxialInertia) {
  GraphFile f = load_graph_file(std::string(LOOPSIM_ASSETS) + "/mechanisms/hexapod_6rss.json");
  GraphSimulator sim(f.mechanism, Eigen::Vector3d::Zero(), kCoastDt, f.home);
  const double w = 5.0;
  for (int k = 1; k < 6; ++k) {
    const int spin = joint_index(f.mechanism, "rod" + std::to_string(k) + ".spin");
    sim.set_joint_rates({{spin, w}});
    const GraphSimulator::Observation o = sim.observe();
    Eigen::VectorXd others = o.qd;
    others[spin] = 0.0;
    EXPECT_LT(max_abs(others), 1e-12) << "rod " << k;
    EXPECT_NEAR(o.kinetic, 0.5 * (0.5 * 0.08 * 0.005 * 0.005) * w * w, 1e-15) << "rod " << k;
  }
}

// The T3 arm's elbow parallelogram keeps the forearm parallel to the crank:
// at every closed pose the forearm's angle from home (shoulder + elbow) is
// the elbow motor's (on the parallelogram branch: poses within 0.2 rad of home).
TEST(GraphExamples, TheT3ForearmKeepsTheElbowMotorsDirection) {
  Loaded m(examples()[3]);
  ASSERT_EQ(m.g.name, "t3-arm");
  const int shoulder = joint_index(m.g, "shoulder"), elbow = joint_index(m.g, "elbow"),
            motor = joint_index(m.g, "elbow.motor");
  std::mt19937 rng(17);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = m.closed_near_home(rng, 0.2);
    EXPECT_NEAR(q[shoulder] + q[elbow], q[motor], 1e-12) << "trial " << trial;
    EXPECT_GT(std::abs(q[elbow]), 1e-3) << "trial " << trial << ": the elbow turned";
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, GraphExample, ::testing::ValuesIn(examples()),
                         [](const ::testing::TestParamInfo<Example>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace loopsim
