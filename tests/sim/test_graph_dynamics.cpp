// The general closed-chain path (graph_*.hpp): a planar four-bar cut three
// ways, its constraint derivatives against finite differences, its dynamics
// against a Lagrange-multiplier solve in all tree coordinates, its energy
// under RK4, and the reference mechanisms against the fast fixed-size path.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "fixtures.hpp"
#include "graph_four_bar.hpp"
#include "graph_lagrange.hpp"
#include "sim/model/graph_from_chains.hpp"

namespace loopsim {
namespace {

using test::FourBarCut;

const Eigen::Vector3d kGravity(0.0, -9.81, 0.0);
constexpr double kDerivative = 1e-7;
constexpr double kAgreement = 1e-9;

// A four-bar's mechanism and workspace, partitioned at its home pose.
struct FourBar {
  GraphMechanism g;
  GraphData d;
  FourBarCut cut;
  explicit FourBar(FourBarCut c) : g(test::four_bar(c)), d(make_graph_data(g)), cut(c) {
    const Eigen::VectorXd q = test::four_bar_state(c, 0.0);
    graph_kinematics(g, d, q, Eigen::VectorXd::Zero(1));
  }
  // A closed state at crank angle t, Newton-polished.
  Eigen::VectorXd closed(double t) {
    Eigen::VectorXd q = test::four_bar_state(cut, t);
    EXPECT_TRUE(graph_close_loops(g, d, q).converged);
    return q;
  }
};

double max_abs(const Eigen::MatrixXd& x) { return x.size() ? x.cwiseAbs().maxCoeff() : 0.0; }

TEST(GraphDynamics, FourBarHasOneDegreeOfFreedomByRankAtHome) {
  for (FourBarCut cut : {FourBarCut::Planar3, FourBarCut::Point}) {
    FourBar fb(cut);
    EXPECT_EQ(fb.d.dof, 1);
    EXPECT_EQ(fb.d.indep, std::vector<int>{0});  // the actuated crank
    EXPECT_LT(max_abs(fb.d.phi), 1e-15);
  }
  FourBar pin(FourBarCut::Point);
  EXPECT_EQ(pin.d.redundant_rows, std::vector<int>{2});  // the pin's out-of-plane row
}

// A = dPhi/dq by central differences, at closed and at open (random) poses.
TEST(GraphDynamics, FourBarJacobianMatchesDifferencesOfTheResidual) {
  FourBar fb(FourBarCut::Planar3);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = fb.closed(3.0 * u(rng));
    if (trial % 2) q += 0.2 * Eigen::VectorXd::NullaryExpr(q.size(), [&] { return u(rng); });
    graph_positions(fb.g, fb.d, q);
    graph_constraints(fb.g, fb.d, false);
    const Eigen::MatrixXd A = fb.d.A;
    Eigen::MatrixXd A_fd(A.rows(), A.cols());
    const double h = 1e-6;
    for (int j = 0; j < q.size(); ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      graph_positions(fb.g, fb.d, qp);
      graph_constraints(fb.g, fb.d, false);
      const Eigen::VectorXd pp = fb.d.phi;
      graph_positions(fb.g, fb.d, qm);
      graph_constraints(fb.g, fb.d, false);
      A_fd.col(j) = (pp - fb.d.phi) / (2 * h);
    }
    EXPECT_LT(max_abs(A - A_fd), kDerivative) << "trial " << trial << "\n" << A << "\n\n" << A_fd;
    worst = std::max(worst, max_abs(A - A_fd));
  }
  std::printf("four-bar A vs differences of Phi: largest difference %.3g\n", worst);
}

// b = Adot qd: central differences of A along qd, times qd.
TEST(GraphDynamics, FourBarBiasMatchesDifferencesOfTheJacobianAlongTheRates) {
  FourBar fb(FourBarCut::Planar3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = fb.closed(3.0 * u(rng));
    const Eigen::VectorXd qd = 2.0 * Eigen::VectorXd::NullaryExpr(q.size(), [&] { return u(rng); });
    graph_positions(fb.g, fb.d, q);
    graph_velocities(fb.g, fb.d, qd);
    graph_constraints(fb.g, fb.d, true);
    const Eigen::VectorXd b = fb.d.b;
    const double h = 1e-6;
    graph_positions(fb.g, fb.d, q + h * qd);
    graph_constraints(fb.g, fb.d, false);
    const Eigen::MatrixXd Ap = fb.d.A;
    graph_positions(fb.g, fb.d, q - h * qd);
    graph_constraints(fb.g, fb.d, false);
    const Eigen::VectorXd b_fd = (Ap - fb.d.A) / (2 * h) * qd;
    EXPECT_LT(max_abs(b - b_fd), kDerivative * std::max(1.0, max_abs(b))) << "trial " << trial;
    worst = std::max(worst, max_abs(b - b_fd) / std::max(1.0, max_abs(b)));
  }
  std::printf("four-bar b vs differences of A along qd: largest relative difference %.3g\n", worst);
}

// The crank accelerations of the four-bar cut `cut` at random closed states
// (the same states and efforts for every cut), checked against the
// Lagrange-multiplier solve.
std::vector<double> crank_accelerations(FourBarCut cut) {
  FourBar fb(cut);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> out;
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const double t = 3.0 * u(rng);
    const Eigen::VectorXd qd_a = Eigen::VectorXd::Constant(1, 3.0 * u(rng));
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(fb.d.n);
    tau[0] = 2.0 * u(rng);  // the crank's motor; the other joints are free
    const Eigen::VectorXd q = fb.closed(t);
    graph_forward_dynamics(fb.g, fb.d, kGravity, q, qd_a, tau);
    const Eigen::VectorXd qdd = test::lagrange_accelerations(fb.d, tau);
    EXPECT_LT(max_abs(fb.d.qdd - qdd), kAgreement * std::max(1.0, max_abs(qdd)))
        << "trial " << trial << "\n" << fb.d.qdd.transpose() << "\n" << qdd.transpose();
    EXPECT_LT(max_abs(fb.d.A * fb.d.qdd + fb.d.b), 1e-10) << "the accelerations close the loop";
    out.push_back(fb.d.qdd_a[0]);
    worst = std::max(worst, max_abs(fb.d.qdd - qdd) / std::max(1.0, max_abs(qdd)));
  }
  std::printf("four-bar cut %d (n = %d): qdd vs Lagrange multipliers, largest relative difference %.6g\n",
              static_cast<int>(cut), fb.d.n, worst);
  return out;
}

TEST(GraphDynamics, FourBarForwardDynamicsAgreesWithLagrangeMultipliers) {
  crank_accelerations(FourBarCut::Planar3);
}

// The 6-row weld on a planar mechanism: rows z, rot x, rot y are redundant,
// and the motion is that of the Planar3 cut (and of the Point cut's branches).
TEST(GraphDynamics, FourBarWithRedundantWeldRowsDropsThemAndMovesTheSame) {
  FourBar weld(FourBarCut::Weld);
  EXPECT_EQ(weld.d.rank, 3);
  EXPECT_EQ(weld.d.dof, 1);
  EXPECT_EQ(weld.d.redundant_rows, (std::vector<int>{2, 3, 4}));
  const std::vector<double> planar = crank_accelerations(FourBarCut::Planar3);
  const std::vector<double> welded = crank_accelerations(FourBarCut::Weld);
  const std::vector<double> pinned = crank_accelerations(FourBarCut::Point);
  double worst = 0.0;
  for (size_t k = 0; k < planar.size(); ++k) {
    const double scale = std::max(1.0, std::abs(planar[k]));
    EXPECT_NEAR(welded[k], planar[k], kAgreement * scale) << "state " << k;
    EXPECT_NEAR(pinned[k], planar[k], kAgreement * scale) << "state " << k;
    worst = std::max({worst, std::abs(welded[k] - planar[k]) / scale, std::abs(pinned[k] - planar[k]) / scale});
  }
  std::printf("weld/pin vs planar cut: largest relative crank qdd difference %.3g\n", worst);
}

TEST(GraphDynamics, FourBarInverseThenForwardRoundTrip) {
  FourBar fb(FourBarCut::Point);
  const Eigen::VectorXd q = fb.closed(0.7);
  const Eigen::VectorXd qd_a = Eigen::VectorXd::Constant(1, 1.5), qdd_a = Eigen::VectorXd::Constant(1, -2.0);
  const Eigen::VectorXd T_a = graph_inverse_dynamics(fb.g, fb.d, kGravity, q, qd_a, qdd_a);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(fb.d.n);
  tau[0] = T_a[0];
  graph_forward_dynamics(fb.g, fb.d, kGravity, q, qd_a, tau);
  EXPECT_NEAR(fb.d.qdd_a[0], qdd_a[0], 1e-12);
}


// RK4 on (q, qd_a) with qd = G qd_a, each step followed by the Newton
// projection of the dependent coordinates onto Phi = 0 (the rates then satisfy
// A qd = 0 through G): gravity only, no actuation, 2 s at dt = 1e-3.
TEST(GraphDynamics, FourBarConservesEnergyUnderRk4WithProjection) {
  FourBar fb(FourBarCut::Planar3);
  GraphMechanism& g = fb.g;
  GraphData& d = fb.d;
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(d.n);
  auto rates = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& qdot, Eigen::VectorXd& vdot) {
    graph_forward_dynamics(g, d, kGravity, q, v, tau);
    qdot = d.G * v;
    vdot = d.qdd_a;
  };
  Eigen::VectorXd q = fb.closed(0.4), v = Eigen::VectorXd::Zero(1);
  graph_kinematics(g, d, q, v);
  const double E0 = graph_energy(g, d, kGravity, q, d.G * v);
  double drift = 0.0, closure = 0.0, peak_ke = 0.0, rate_closure = 0.0;
  const double dt = 1e-3;
  for (int step = 0; step < 2000; ++step) {
    Eigen::VectorXd k1q, k1v, k2q, k2v, k3q, k3v, k4q, k4v;
    rates(q, v, k1q, k1v);
    rates(q + 0.5 * dt * k1q, v + 0.5 * dt * k1v, k2q, k2v);
    rates(q + 0.5 * dt * k2q, v + 0.5 * dt * k2v, k3q, k3v);
    rates(q + dt * k3q, v + dt * k3v, k4q, k4v);
    q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    const GraphClosureResult cr = graph_close_loops(g, d, q);
    ASSERT_TRUE(cr.converged) << "step " << step;
    closure = std::max(closure, cr.residual);
    graph_kinematics(g, d, q, v);
    const Eigen::VectorXd qd = d.G * v;
    rate_closure = std::max(rate_closure, max_abs(d.A * qd));
    const double E = graph_energy(g, d, kGravity, q, qd);
    peak_ke = std::max(peak_ke, 0.5 * qd.dot(d.M * qd));
    drift = std::max(drift, std::abs(E - E0));
  }
  std::printf("four-bar RK4 2 s: energy drift %.3g J of peak kinetic %.4g J (relative %.3g), closure %.3g m, "
              "|A qd| %.3g, crank at %.4f rad\n", drift, peak_ke, drift / peak_ke, closure, rate_closure, q[0]);
  EXPECT_GT(peak_ke, 0.1) << "the four-bar must actually swing";
  EXPECT_LT(drift / peak_ke, 1e-8);
  EXPECT_LT(closure, 1e-12);
  EXPECT_LT(rate_closure, 1e-12);
}

// The graph path on a fully parallel reference mechanism against the fast
// fixed-size path (forward_dynamics.hpp): independent = actuated joints.
template <int N>
void check_against_fast_path(const std::string& scene_file) {
  const std::string& scene_name = scene_file;
  Simulator<N> sim(load_scene(scene_file));
  const Model<N>& m = sim.model();
  Data<N>& fast = sim.data();
  const Eigen::Vector3d gravity = sim.scene().gravity;
  const MechanismDesc& desc = sim.scene().mechanism;
  const GraphMechanism g = graph_from_chains(desc);
  const ChainGraphIndex ix = chain_graph_index(desc);
  GraphData d = make_graph_data(g);
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    const JointVector<N> qd_a = test::random_vector<N>(rng, 1.0), tau = test::random_vector<N>(rng, 2.0);
    forward_dynamics(m, fast, ConstraintSettings{}, gravity, phi, qd_a, tau);
    Eigen::VectorXd q(d.n), tau_tree = Eigen::VectorXd::Zero(d.n);
    for (int r = 0; r < N; ++r) {
      for (int j = 0; j < N; ++j) q[ix.chain_joint(r, j)] = phi[Model<N>::phi_index(r, j)];
      tau_tree[ix.chain_joint(r, m.chains[r].actuated)] = tau[r];
    }
    d.partitioned = false;
    graph_forward_dynamics(g, d, gravity, q, Eigen::VectorXd(qd_a), tau_tree);
    ASSERT_EQ(d.dof, N);
    EXPECT_LT(max_abs(d.phi), 1e-9) << "the fast path's state is closed in the graph too";
    const Eigen::VectorXd fast_qdd = fast.qdd_a;
    const double err = max_abs(d.qdd_a - fast_qdd) / std::max(1.0, max_abs(fast_qdd));
    worst = std::max(worst, err);
    EXPECT_LT(err, kAgreement) << scene_name << " trial " << trial << "\n"
                               << d.qdd_a.transpose() << "\n" << fast_qdd.transpose();
  }
  std::printf("%s: graph vs fast path, largest relative qdd_a difference %.3g\n",
              scene_name.substr(scene_name.rfind('/') + 1).c_str(), worst);
}

TEST(GraphDynamics, AgreesWithTheFastPathOnThePlanarShoulder) {
  check_against_fast_path<3>(test::scene_path(test::shoulder));
}
TEST(GraphDynamics, AgreesWithTheFastPathOnTheStewartPlatform) {
  check_against_fast_path<6>(test::scene_path(test::stewart));
}
// The variants with the platform's centre of mass off its frame and full inertias (tests/data/).
TEST(GraphDynamics, AgreesWithTheFastPathOnTheOffCentreFullInertiaShoulder) {
  check_against_fast_path<3>(test::data_path("shoulder-offset-track"));
}
TEST(GraphDynamics, AgreesWithTheFastPathOnTheOffCentreFullInertiaStewartPlatform) {
  check_against_fast_path<6>(test::data_path("stewart-offset-track"));
}

}  // namespace
}  // namespace loopsim
