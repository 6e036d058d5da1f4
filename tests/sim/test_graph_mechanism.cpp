// The graph mechanism's data (graph_mechanism.hpp, graph_from_chains.hpp):
// validation messages, the conversion of the reference mechanisms, every cut
// kind's constraint derivatives in space, and partitions other than the
// actuated joints.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "fixtures.hpp"
#include "graph_four_bar.hpp"
#include "sim/model/graph_from_chains.hpp"

namespace loopsim {
namespace {

using test::FourBarCut;

// validate(g) throws an InputError whose message contains `field`.
void expect_rejected(const GraphMechanism& g, const std::string& field) {
  try {
    validate(g);
    ADD_FAILURE() << "accepted; expected an error naming " << field;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(field), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

TEST(GraphMechanism, ValidationNamesTheField) {
  const GraphMechanism ok = test::four_bar(FourBarCut::Planar3);
  EXPECT_NO_THROW(validate(ok));
  GraphMechanism g = ok;
  g.bodies.push_back(GraphBody{"loose", 1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  expect_rejected(g, "bodies[5] (loose): no parent joint");
  g = ok;
  g.joints.push_back(test::revolute("extra", 1, 2, Pose{}));
  expect_rejected(g, "bodies[2] (coupler): two parent joints");
  g = ok;
  g.cuts[0].body_b = 9;
  expect_rejected(g, "cuts[0] (weld).body_b");
  g = ok;
  g.joints[1].axis = Eigen::Vector3d(0.0, 0.0, 1.1);
  expect_rejected(g, "joints[1] (coupler).axis");
  g = ok;
  g.bodies[2].mass = -1.0;
  expect_rejected(g, "bodies[2] (coupler).mass");
  g = ok;
  g.joints[0].child = 0;
  expect_rejected(g, "joints[0] (crank).child");
  g = ok;  // crank hangs from the coupler, the coupler from the crank
  g.joints[0].parent = 2;
  expect_rejected(g, "cycle");
}

TEST(GraphMechanism, ConversionKeepsTheMassAndCutsEveryChainToChainZero) {
  for (const char* name : {test::shoulder, test::stewart}) {
    const Scene scene = test::scene(name);
    const MechanismDesc& m = scene.mechanism;
    const GraphMechanism g = graph_from_chains(m);
    EXPECT_NO_THROW(validate(g));
    size_t joints = 0;
    for (const ChainDesc& c : m.chains) joints += c.joints.size();
    EXPECT_EQ(g.joints.size(), joints);
    EXPECT_EQ(g.bodies.size(), joints + 1);
    ASSERT_EQ(g.cuts.size(), m.chains.size() - 1);
    const CutKind kind = m.task == TaskSpace::Planar ? CutKind::Planar3 : CutKind::Weld;
    for (const GraphCut& c : g.cuts) EXPECT_EQ(c.kind, kind);
    double mass = 0.0;
    for (const GraphBody& b : g.bodies) mass += b.mass;
    EXPECT_NEAR(mass, total_mass(m), 1e-12) << name;
  }
}

TEST(GraphMechanism, MergedMassesKeepMassCentreAndInertiaAboutTheOrigin) {
  GraphBody a{"a", 2.0, Eigen::Vector3d(0.1, 0.0, 0.3), Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal()};
  GraphBody b{"b", 0.5, Eigen::Vector3d(-0.4, 0.2, 0.0), Eigen::Matrix3d::Identity() * 0.1};
  const GraphBody s = merge_masses(a, b);
  auto about_origin = [](const GraphBody& x) {
    return Eigen::Matrix3d(x.inertia + x.mass * (x.com.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                 x.com * x.com.transpose()));
  };
  EXPECT_DOUBLE_EQ(s.mass, 2.5);
  EXPECT_LT((s.mass * s.com - a.mass * a.com - b.mass * b.com).norm(), 1e-15);
  EXPECT_LT((about_origin(s) - about_origin(a) - about_origin(b)).cwiseAbs().maxCoeff(), 1e-14);
}

// A spatial tree (two branches, general axes, a prismatic) with one cut of
// every kind between the branches' ends, at random (open) poses.
GraphMechanism every_cut_kind(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto unit = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized(); };
  auto pose = [&] {
    Pose p;
    p.R = Eigen::AngleAxisd(3.0 * u(rng), unit()).toRotationMatrix();
    p.p = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    return p;
  };
  GraphMechanism g;
  g.name = "every-cut";
  for (int b = 0; b < 6; ++b) g.bodies.push_back(GraphBody{"b" + std::to_string(b), 1.0, unit() * 0.1,
                                                           Eigen::Matrix3d::Identity() * 0.01});
  const int parents[5] = {0, 1, 2, 0, 4};
  for (int j = 0; j < 5; ++j) {
    GraphJoint gj = test::revolute("j" + std::to_string(j), parents[j], j + 1, pose());
    gj.axis = unit();
    if (j == 1) gj.type = JointType::Prismatic;
    g.joints.push_back(gj);
  }
  for (CutKind k : {CutKind::Weld, CutKind::Point, CutKind::Revolute, CutKind::Universal, CutKind::Prismatic,
                    CutKind::Planar3})
    g.cuts.push_back(GraphCut{"cut", k, 3, 5, pose(), pose()});
  return g;
}

TEST(GraphMechanism, EveryCutKindHasTheJacobianAndBiasOfItsResidual) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const GraphMechanism g = every_cut_kind(rng);
  GraphData d = make_graph_data(g);
  ASSERT_EQ(d.m, 6 + 3 + 5 + 4 + 5 + 3);
  auto at = [&](const Eigen::VectorXd& q) {
    graph_positions(g, d, q);
    graph_constraints(g, d, false);
  };
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = Eigen::VectorXd::NullaryExpr(d.n, [&] { return 2.0 * u(rng); });
    const Eigen::VectorXd qd = Eigen::VectorXd::NullaryExpr(d.n, [&] { return 2.0 * u(rng); });
    graph_positions(g, d, q);
    graph_velocities(g, d, qd);
    graph_constraints(g, d, true);
    const Eigen::MatrixXd A = d.A;
    const Eigen::VectorXd b = d.b;
    Eigen::MatrixXd A_fd(d.m, d.n);
    for (int j = 0; j < d.n; ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      at(qp);
      const Eigen::VectorXd pp = d.phi;
      at(qm);
      A_fd.col(j) = (pp - d.phi) / (2 * h);
    }
    at(q + h * qd);
    const Eigen::MatrixXd Ap = d.A;
    at(q - h * qd);
    const Eigen::VectorXd b_fd = (Ap - d.A) / (2 * h) * qd;
    EXPECT_LT((A - A_fd).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
    EXPECT_LT((b - b_fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, b.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(GraphMechanism, StewartPlatformHasSixDegreesOfFreedomAndNoRedundantRows) {
  const Scene scene = test::scene(test::stewart);
  const GraphMechanism g = graph_from_chains(scene.mechanism);
  GraphData d = make_graph_data(g);
  Simulator<6> sim(scene);
  Eigen::VectorXd q(d.n);
  for (int i = 0; i < d.n; ++i) q[i] = sim.phi()[i];  // chain-major, as Model<6>::phi_index
  graph_kinematics(g, d, q, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(d.m, 30);
  EXPECT_EQ(d.rank, 30);
  EXPECT_EQ(d.dof, 6);
  EXPECT_TRUE(d.redundant_rows.empty());
  EXPECT_LT(d.phi.cwiseAbs().maxCoeff(), 1e-9);
}

// With no actuated joint the partition picks an independent coordinate of its
// own; the motion still satisfies the Lagrange-multiplier equations.
TEST(GraphMechanism, UnactuatedFourBarChoosesItsOwnIndependentCoordinate) {
  GraphMechanism g = test::four_bar(FourBarCut::Point);
  g.joints[0].actuated = false;
  GraphData d = make_graph_data(g);
  Eigen::VectorXd q = test::four_bar_state(FourBarCut::Point, 0.8);
  graph_kinematics(g, d, q, Eigen::VectorXd::Zero(1));
  ASSERT_EQ(d.indep.size(), 1u);
  ASSERT_EQ(d.dep.size(), 2u);
  const Eigen::VectorXd tau = Eigen::Vector3d(0.3, -0.2, 0.1);
  graph_forward_dynamics(g, d, Eigen::Vector3d(0.0, -9.81, 0.0), q, Eigen::VectorXd::Constant(1, 1.3), tau);
  // the Lagrange residual: M qdd + C - tau lies in the row space of A
  const Eigen::VectorXd f = d.M * d.qdd + d.C - tau;
  EXPECT_LT((d.G.transpose() * f).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((d.A * d.qdd + d.b).cwiseAbs().maxCoeff(), 1e-12);
}

// Two actuated joints on a 1-DOF four-bar (redundant actuation): one of them
// is independent, the other dependent, and G still closes the rates.
TEST(GraphMechanism, MoreActuatedJointsThanDegreesOfFreedomKeepOneIndependent) {
  GraphMechanism g = test::four_bar(FourBarCut::Point);
  g.joints[2].actuated = true;
  GraphData d = make_graph_data(g);
  graph_kinematics(g, d, test::four_bar_state(FourBarCut::Point, 0.8), Eigen::VectorXd::Constant(1, 1.0));
  ASSERT_EQ(d.indep.size(), 1u);
  EXPECT_TRUE(g.joints[d.indep[0]].actuated);
  EXPECT_EQ(std::count(d.dep.begin(), d.dep.end(), d.indep[0] == 0 ? 2 : 0), 1) << "the other actuated joint";
  EXPECT_LT((d.A * d.G).cwiseAbs().maxCoeff(), 1e-12);
}

// A second cut repeating the first's closure (a Point cut on the Planar3's
// frames): its in-plane rows are nonzero but dependent, and are dropped.
TEST(GraphMechanism, RepeatedClosureRowsAreFoundRedundantAndChangeNothing) {
  const GraphMechanism single = test::four_bar(FourBarCut::Planar3);
  GraphMechanism twice = single;
  GraphCut again = single.cuts[0];
  again.kind = CutKind::Point;
  twice.cuts.push_back(again);
  GraphData d1 = make_graph_data(single), d2 = make_graph_data(twice);
  const Eigen::VectorXd q = test::four_bar_state(FourBarCut::Planar3, 1.1);
  const Eigen::VectorXd qd_a = Eigen::VectorXd::Constant(1, -0.7);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(4);
  tau[0] = 0.4;
  const Eigen::Vector3d gravity(0.0, -9.81, 0.0);
  graph_forward_dynamics(single, d1, gravity, q, qd_a, tau);
  graph_forward_dynamics(twice, d2, gravity, q, qd_a, tau);
  EXPECT_EQ(d2.m, 6);
  EXPECT_EQ(d2.rank, 3);
  EXPECT_EQ(d2.redundant_rows.size(), 3u);
  EXPECT_NE(std::find(d2.redundant_rows.begin(), d2.redundant_rows.end(), 5), d2.redundant_rows.end())
      << "the Point cut's out-of-plane row";
  EXPECT_NEAR(d2.qdd_a[0], d1.qdd_a[0], 1e-9 * std::max(1.0, std::abs(d1.qdd_a[0])));
}

// A spatial RSSR linkage: a crank about z, a coupler on a spherical joint
// (three revolutes about x, y, z) at the crank's end, a rocker about x, the
// coupler's other end pinned to the rocker's by a Point cut (a second
// spherical). 5 coordinates, 3 rows: 2 DOF (the crank and the coupler's idle
// spin), so one passive joint joins the actuated crank as independent.
GraphMechanism rssr() {
  GraphMechanism g;
  g.name = "rssr";
  const Eigen::Vector3d A(0.1, 0.0, 0.0), B(0.3, 0.15, 0.2), O4(0.3, 0.15, -0.1);
  auto body = [](const std::string& name, double mass, const Eigen::Vector3d& com) {
    return GraphBody{name, mass, com, Eigen::Vector3d(2e-3, 3e-3, 1e-3).asDiagonal() * mass};
  };
  g.bodies = {body("ground", 0.0, A), body("crank", 1.0, A / 2), body("s1", 0.0, A), body("s2", 0.0, A),
              body("coupler", 1.5, (B - A) / 2 + Eigen::Vector3d(0.0, 0.01, 0.0)),
              body("rocker", 0.8, (B - O4) / 2)};
  g.joints.push_back(test::revolute("crank", 0, 1, Pose{}, true));
  const Eigen::Vector3d axes[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  for (int k = 0; k < 3; ++k) {
    GraphJoint j = test::revolute("sphere" + std::to_string(k), k + 1, k + 2, k == 0 ? test::at(A.x()) : Pose{});
    j.axis = axes[k];
    g.joints.push_back(j);
  }
  Pose rocker_origin;
  rocker_origin.p = O4;
  GraphJoint rocker = test::revolute("rocker", 0, 5, rocker_origin);
  rocker.axis = Eigen::Vector3d::UnitX();
  g.joints.push_back(rocker);
  Pose on_coupler, on_rocker;
  on_coupler.p = B - A;
  on_rocker.p = B - O4;
  g.cuts.push_back(GraphCut{"sphere2", CutKind::Point, 4, 5, on_coupler, on_rocker});
  return g;
}

TEST(GraphMechanism, SpatialRssrWithTwoDegreesOfFreedomAgreesWithLagrangeMultipliers) {
  const GraphMechanism g = rssr();
  GraphData d = make_graph_data(g);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  graph_kinematics(g, d, q, Eigen::VectorXd::Zero(2));
  ASSERT_EQ(d.dof, 2);
  ASSERT_EQ(d.indep.size(), 2u);
  EXPECT_EQ(d.indep[0], 0);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d gravity(0.0, 0.0, -9.81);
  for (int trial = 0; trial < 10; ++trial) {
    const double dq0 = 0.05 * u(rng), dq1 = 0.05 * u(rng);
    for (int s = 0; s < 5; ++s) {  // continuation keeps the assembly branch
      q[d.indep[0]] += dq0;
      q[d.indep[1]] += dq1;
      ASSERT_TRUE(graph_close_loops(g, d, q).converged) << "trial " << trial;
    }
    const Eigen::VectorXd qd_a = Eigen::Vector2d(u(rng), u(rng));
    const Eigen::VectorXd tau = Eigen::VectorXd::NullaryExpr(5, [&] { return u(rng); });
    graph_forward_dynamics(g, d, gravity, q, qd_a, tau);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(8, 8);
    Eigen::VectorXd rhs(8);
    K.topLeftCorner(5, 5) = d.M;
    K.topRightCorner(5, 3) = d.A.transpose();
    K.bottomLeftCorner(3, 5) = d.A;
    rhs << tau - d.C, -d.b;
    const Eigen::VectorXd qdd = K.fullPivLu().solve(rhs).head(5);
    EXPECT_LT((d.qdd - qdd).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, qdd.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\n" << d.qdd.transpose() << "\n" << qdd.transpose();
  }
}

}  // namespace
}  // namespace loopsim
