// The three loop-constraint methods (paper section 3) against each other and
// against the velocity- and acceleration-level loop closure.
#include <gtest/gtest.h>

#include "fixtures.hpp"

namespace loopsim {
namespace {

constexpr double kAgreement = 1e-9;

template <int N>
struct Evaluated {
  Eigen::Matrix<double, Dims<N>::NP, N> G_ap;
  Eigen::Matrix<double, Dims<N>::NP, 1> Gd_p;
  Eigen::Matrix<double, N, N> G_au;
  Eigen::Matrix<double, N, 1> H_a;
};

template <int N>
Evaluated<N> evaluate(const Model<N>& m, Data<N>& d, Method method, const PhiVector<N>& phi, const JointVector<N>& qd) {
  ConstraintSettings s;
  s.method = method;
  kinematics(m, d, s, phi, qd);
  return {d.G_ap, d.Gd_p, d.G_au, d.H_a};
}

// Every chain carries the platform with the same twist / acceleration.
template <int N>
void check_closure(const Model<N>& m, Data<N>& d, const JointVector<N>& qd, const JointVector<N>& qdd) {
  (void)m;
  Eigen::Matrix<double, N, 1> u0d = Eigen::Matrix<double, N, 1>::Zero(), u0dd = u0d;
  const Eigen::Matrix<double, Dims<N>::NP, 1> pdd = d.G_ap * qdd + d.Gd_p;
  for (int r = 0; r < N; ++r) {
    JointVector<N> qdr = d.phid.template segment<N>(r * N), qddr;
    for (int j = 0; j < N; ++j) qddr[j] = j == d.indep[r] ? qdd[r] : pdd[d.passive_index(r, j)];
    const Eigen::Matrix<double, N, 1> ud = d.J[r] * qdr;
    const Eigen::Matrix<double, N, 1> udd = d.J[r] * qddr + d.H[r];
    if (r == 0) {
      u0d = ud;
      u0dd = udd;
      EXPECT_LT((d.G_au * qd - ud).cwiseAbs().maxCoeff(), kAgreement) << "external kinematics G_a^u (eq 52)";
      EXPECT_LT((d.G_au * qdd + d.H_a - udd).cwiseAbs().maxCoeff(), kAgreement) << "external kinematics H_a (eq 54)";
      continue;
    }
    EXPECT_LT((ud - u0d).cwiseAbs().maxCoeff(), kAgreement) << "velocity closure, chain " << r;
    EXPECT_LT((udd - u0dd).cwiseAbs().maxCoeff(), kAgreement) << "acceleration closure, chain " << r;
  }
}

template <int N>
void check_methods_agree(const std::string& scene_name, bool switched_partition) {
  Simulator<N> sim(test::scene(scene_name));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 25; ++trial) {
    const PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    if (switched_partition)
      for (int r = 0; r < N; ++r) d.indep[r] = (m.chains[r].actuated + 1 + trial % (N - 1)) % N;
    const JointVector<N> qd = test::random_vector<N>(rng, 1.0);
    const Evaluated<N> h = evaluate(m, d, Method::Hocm, phi, qd);
    if (switched_partition && d.rcond_mech < 1e-4) continue;  // that choice is singular here
    check_closure(m, d, qd, test::random_vector<N>(rng, 2.0));
    const Evaluated<N> p = evaluate(m, d, Method::Pcdm, phi, qd);
    check_closure(m, d, qd, test::random_vector<N>(rng, 2.0));
    const Evaluated<N> i = evaluate(m, d, Method::Ictm, phi, qd);
    ASSERT_FALSE(d.fell_back);
    check_closure(m, d, qd, test::random_vector<N>(rng, 2.0));
    const double scale = 1.0 + h.G_ap.cwiseAbs().maxCoeff();
    EXPECT_LT((p.G_ap - h.G_ap).cwiseAbs().maxCoeff(), kAgreement * scale) << "pcdm vs hocm G, trial " << trial;
    EXPECT_LT((i.G_ap - h.G_ap).cwiseAbs().maxCoeff(), kAgreement * scale) << "ictm vs hocm G, trial " << trial;
    const double scale2 = 1.0 + h.Gd_p.cwiseAbs().maxCoeff();
    EXPECT_LT((p.Gd_p - h.Gd_p).cwiseAbs().maxCoeff(), kAgreement * scale2) << "pcdm vs hocm Gdot qdot";
    EXPECT_LT((i.Gd_p - h.Gd_p).cwiseAbs().maxCoeff(), kAgreement * scale2) << "ictm vs hocm Gdot qdot";
    EXPECT_LT((i.G_au - h.G_au).cwiseAbs().maxCoeff(), kAgreement * scale) << "ictm vs hocm G_a^u";
    EXPECT_LT((i.H_a - h.H_a).cwiseAbs().maxCoeff(), kAgreement * scale2) << "ictm vs hocm H_a";
    EXPECT_LT((p.H_a - h.H_a).cwiseAbs().maxCoeff(), kAgreement * scale2) << "pcdm vs hocm H_a";
  }
}

TEST(LoopConstraints, ThreeMethodsAgreeOnPlanarShoulder) { check_methods_agree<3>(test::shoulder, false); }
TEST(LoopConstraints, ThreeMethodsAgreeOnStewartPlatform) { check_methods_agree<6>(test::stewart, false); }
TEST(LoopConstraints, ThreeMethodsAgreeWithOtherIndependentJointsOnPlanarShoulder) {
  check_methods_agree<3>(test::shoulder, true);
}
TEST(LoopConstraints, ThreeMethodsAgreeWithOtherIndependentJointsOnStewartPlatform) {
  check_methods_agree<6>(test::stewart, true);
}

// A chain at full extension: its own Jacobian is singular (the paper's
// algorithmic singularity) while the mechanism is not. ICTM must fall back,
// count it, and return HOCM's answer.
TEST(LoopConstraints, IctmFallsBackAtAChainExtension) {
  Simulator<3> sim(test::scene("shoulder-coast"));
  const Model<3>& m = sim.model();
  Data<3>& d = sim.data();
  const PhiVector<3> phi = test::chain0_straight(sim);
  ASSERT_FALSE(::testing::Test::HasFailure());
  ASSERT_EQ(phi[1], 0.0);
  const JointVector<3> qd(0.3, -0.2, 0.1);
  const Evaluated<3> h = evaluate(m, d, Method::Hocm, phi, qd);
  EXPECT_GT(d.rcond_mech, 1e-4) << "the mechanism itself is regular here";
  const long before = d.fallbacks;
  const Evaluated<3> i = evaluate(m, d, Method::Ictm, phi, qd);
  EXPECT_TRUE(d.fell_back);
  EXPECT_EQ(d.fallbacks, before + 1);
  EXPECT_LT(d.rcond_chain_min, 1e-12);
  EXPECT_TRUE(i.G_ap.allFinite());
  EXPECT_LT((i.G_ap - h.G_ap).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((i.Gd_p - h.Gd_p).cwiseAbs().maxCoeff(), 1e-12);
}

// The loop-closure Newton correction solved chain by chain (intermediate
// coordinates) equals the dense solve of [A] dp = f, and refuses at a chain
// singularity instead of dividing by it.
template <int N>
void check_closure_step(const std::string& scene_name) {
  Simulator<N> sim(test::scene(scene_name));
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  std::mt19937 rng(9);
  using VecP = Eigen::Matrix<double, Dims<N>::NP, 1>;
  for (int trial = 0; trial < 5; ++trial) {
    PhiVector<N> phi = test::random_closed_state(sim, rng, N == 3 ? 0.3 : 0.08);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    for (int k = 0; k < Dims<N>::NPHI; ++k) phi[k] += u(rng);  // open the loops a little
    open_chain_positions(m, d, phi);
    VecP f, dp_chains;
    closure_residual_norm(m, d, &f);
    ASSERT_TRUE(closure_step_by_chains(m, d, f, dp_chains));
    hocm_assemble(d);
    d.luA.compute(d.A);
    VecP dp_dense = f;
    d.luA.solve_in_place(dp_dense);
    EXPECT_LT((dp_chains - dp_dense).cwiseAbs().maxCoeff(), 1e-10 * std::max(1e-3, dp_dense.norm())) << trial;
  }
}

TEST(LoopClosure, ChainByChainNewtonStepEqualsTheDenseSolveOnPlanarShoulder) { check_closure_step<3>(test::shoulder); }
TEST(LoopClosure, ChainByChainNewtonStepEqualsTheDenseSolveOnStewartPlatform) { check_closure_step<6>(test::stewart); }

TEST(LoopClosure, ChainByChainNewtonStepRefusesAtAChainExtension) {
  Simulator<3> sim(test::scene("shoulder-coast"));
  const Model<3>& m = sim.model();
  Data<3>& d = sim.data();
  const PhiVector<3> phi = test::chain0_straight(sim);
  ASSERT_FALSE(::testing::Test::HasFailure());
  open_chain_positions(m, d, phi);
  Eigen::Matrix<double, Dims<3>::NP, 1> f = Eigen::Matrix<double, Dims<3>::NP, 1>::Constant(1e-4), dp;
  dp.setConstant(7.0);
  EXPECT_FALSE(closure_step_by_chains(m, d, f, dp));
  EXPECT_EQ(dp[0], 7.0) << "left untouched";
  PhiVector<3> opened = phi;
  opened[4] += 1e-4;
  EXPECT_TRUE(project_to_closure(m, d, opened).converged) << "the projection still closes the loops there";
}

}  // namespace
}  // namespace loopsim
