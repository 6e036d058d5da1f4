// chain_pack.hpp: the per-chain stages run on the chains side by side in SIMD
// lanes against the same stages one chain at a time, on every mechanism and
// every instruction set this CPU has; which mechanisms get a pack.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "fixtures.hpp"
#include "sim/algorithm/observables.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

// Each lane does the one-chain code's operations; only where Eigen sums a
// product for the lane scalar in another association than for double do the
// results differ, by rounding.
constexpr double kAgreement = 1e-13;

template <class A, class B>
double relative_gap(const A& a, const B& b) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

std::vector<PackIsa> isas_here() {
  std::vector<PackIsa> out;
  for (PackIsa isa : {PackIsa::Avx2, PackIsa::Avx512})
    if (pack_kernels<6>(isa) && pack_kernels<6>(isa)->isa == isa) out.push_back(isa);
  return out;
}

// Every chain made unlike the others in everything a lane reads from its own
// chain (masses, centres of mass, inertias, base and platform anchors), with
// the joint types and axes kept, so the chains still pack: a lane that reads
// another chain's parameter, or a chain's result stored at a lane's index,
// changes the numbers. The odd chains' inertias are turned off their axes
// (not diagonal), so the pack takes the general product for some lanes only.
Scene distinct_chains(Scene s) {
  MechanismDesc& m = s.mechanism;
  const bool planar = m.task == TaskSpace::Planar;
  for (size_t r = 0; r < m.chains.size(); ++r) {
    ChainDesc& c = m.chains[r];
    const double k = 1.0 + 0.09 * static_cast<double>(r + 1), e = 1e-3 * static_cast<double>(r + 1);
    for (BodyDesc& b : c.bodies) {
      if (b.mass == 0.0) continue;
      b.mass *= k;
      b.com += Eigen::Vector3d(2.0 * e, -1.5 * e, planar ? 0.0 : 3.0 * e);
      Eigen::Matrix3d I = b.inertia * k;
      if (r % 2 == 1) {
        const Eigen::Vector3d axis = planar ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(1.0, 2.0, 0.5).normalized();
        const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3 * static_cast<double>(r), axis).toRotationMatrix();
        I = R * I * R.transpose();
      }
      b.inertia = I;
    }
    c.joints[0].origin.p += Eigen::Vector3d(1.5 * e, e, 0.0);
    c.platform_frame.p += Eigen::Vector3d(-e, 0.5 * e, 0.0);
  }
  return s;
}

// An independent coordinate per chain: the actuated joint for about half of
// the chains, another joint of the chain for the rest, drawn so that the
// moved chains rarely line up with the lanes of a pack.
template <int N>
std::array<int, N> random_partition(const Model<N>& m, std::mt19937& rng) {
  std::uniform_int_distribution<int> coin(0, 1), other(1, N - 1);
  std::array<int, N> indep;
  for (int r = 0; r < N; ++r) indep[r] = coin(rng) ? m.chains[r].actuated : (m.chains[r].actuated + other(rng)) % N;
  return indep;
}

template <int N>
void compare_on(const Scene& scene, const std::string& label) {
  Simulator<N> sim(scene);
  const MechanismDesc& desc = sim.scene().mechanism;
  const Model<N> one = build_model<N>(desc);
  ASSERT_EQ(one.pack, nullptr);
  const Eigen::Vector3d g = sim.scene().gravity;
  const PackKernels<N>* done = nullptr;
  for (PackIsa isa : isas_here()) {
    const Model<N> packed = build_model<N>(desc, pack_kernels<N>(isa));
    ASSERT_NE(packed.pack, nullptr) << label << ": the chains no longer pack";
    if (packed.pack == done) continue;  // the planar mechanisms take AVX2's kernels for both
    done = packed.pack;
    isa = packed.pack->isa;
    SCOPED_TRACE(label + " " + pack_isa_name(isa));
    Data<N> da(one), db(packed);
    std::mt19937 rng(11);
    ConstraintSettings cs;
    double worst = 0.0;
    const char* worst_what = "";
    int compared = 0, moved = 0;
    for (int trial = 0; trial < 40; ++trial) {
      const PhiVector<N> phi = test::random_closed_state(sim, rng, 0.12);
      const JointVector<N> qd = test::random_vector<N>(rng, 1.5), tau = test::random_vector<N>(rng, 20.0);
      // the rows land where Data says, for any partition
      const std::array<int, N> indep = trial < 5 ? sim.data().indep : random_partition(one, rng);
      for (int r = 0; r < N; ++r) da.indep[r] = db.indep[r] = indep[r];
      forward_dynamics(one, da, cs, g, phi, qd, tau);
      if (da.fell_back || !(da.rcond_mech > 1e-6)) continue;  // a partition singular here: nothing to compare
      forward_dynamics(packed, db, cs, g, phi, qd, tau);
      ASSERT_FALSE(da.packed);
      ASSERT_TRUE(db.packed) << "trial " << trial;
      ASSERT_FALSE(db.fell_back);
      ++compared;
      for (int r = 0; r < N; ++r) moved += indep[r] != one.chains[r].actuated;
      auto note = [&](const char* what, double gap) {
        if (gap > worst) { worst = gap; worst_what = what; }
      };
      // The mechanism-level terms are sums of products with [G_a^p] (the
      // second-order ones and [I_aa], C_a with it twice): where a partition is
      // far from the actuated joints, |G_a^p| amplifies the rounding. qdd_a
      // by its residual in the one-chain system (a badly conditioned [I_aa]
      // amplifies rounding too).
      const double amp = std::max(1.0, da.G_ap.cwiseAbs().maxCoeff()), amp2 = amp * amp;
      const JointVector<N> residual = da.I_aa * (db.qdd_a - da.qdd_a);
      note("qdd_a / |G_ap|^2", residual.cwiseAbs().maxCoeff() / std::max(1.0, (tau - da.C_a).cwiseAbs().maxCoeff()) / amp2);
      note("I_aa / |G_ap|^2", relative_gap(db.I_aa, da.I_aa) / amp2);
      note("C_a / |G_ap|^2", relative_gap(db.C_a, da.C_a) / amp2);
      note("G_ap / |G_ap|", relative_gap(db.G_ap, da.G_ap) / amp);
      note("G_au / |G_ap|", relative_gap(db.G_au, da.G_au) / amp);
      note("Gd_p / |G_ap|^2", relative_gap(db.Gd_p, da.Gd_p) / amp2);
      note("H_a / |G_ap|^2", relative_gap(db.H_a, da.H_a) / amp2);
      note("V_p / |G_ap|^2", relative_gap(db.V_p, da.V_p) / amp2);  // quadratic in the joint rates
      for (int r = 0; r < N; ++r) {
        note("M", relative_gap(db.M[r], da.M[r]));
        note("C / |G_ap|^2", relative_gap(db.C[r], da.C[r]) / amp2);  // quadratic in the joint rates
        note("platform frame", relative_gap(db.frames[r].o_P, da.frames[r].o_P));
        note("platform frame", relative_gap(db.frames[r].R_P, da.frames[r].R_P));
      }
      // a reciprocal condition number is as accurate as the inverse it comes from: eps / rcond
      note("rcond_chain_min x rcond", std::abs(db.rcond_chain_min - da.rcond_chain_min));
      note("rcond_mech x rcond", std::abs(db.rcond_mech - da.rcond_mech));
      // the bodies' centres (the pack's own, one chain at a time's from the frames)
      const double ea = potential_energy(one, da, g), eb = potential_energy(packed, db, g);
      note("potential energy", std::abs(ea - eb) / std::max(1.0, std::abs(ea)));
      EXPECT_EQ(da.evaluations, db.evaluations);
    }
    EXPECT_GE(compared, 20) << "too few usable partitions";
    EXPECT_GE(4 * moved, N * compared) << "too few chains away from their actuated joint";
    EXPECT_LT(worst, kAgreement) << worst_what;
    std::printf("%s %s: largest relative difference %.2e (%s) over %d states and partitions\n", label.c_str(),
                pack_isa_name(isa), worst, worst_what, compared);
  }
}

template <int N>
void compare_on(const char* scene_name) {
  compare_on<N>(test::scene(scene_name), scene_name);
  compare_on<N>(distinct_chains(test::scene(scene_name)), std::string(scene_name) + " (every chain distinct)");
}

// The mechanism-level kernels (a row of 6 per vector of 8) do SmallLU::invert's
// and the double product's operations element by element: the same bits, on
// every instruction set this CPU has (forward dynamics uses them on AVX-512
// only; AVX2 builds them for this test).
void check_row_kernels(const PackKernels<6>* k);

TEST(ChainPack, RowKernelsGiveTheSameBitsAsTheDoubleCode) {
  int tested = 0;
  for (PackIsa isa : {PackIsa::Avx2, PackIsa::Avx512}) {
    const PackKernels<6>* k = pack_kernels_with_rows(isa);
    if (!k) continue;
    SCOPED_TRACE(pack_isa_name(isa));
    ASSERT_EQ(k->isa, isa);
    ASSERT_TRUE(k->invert && k->first_order_mechanism && k->closed_chain);
    ASSERT_NO_FATAL_FAILURE(check_row_kernels(k));
    std::printf("row kernels on %s: the same bits as the double code over 200 cases\n", pack_isa_name(isa));
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "no AVX2 on this CPU: there are no row kernels to test";
}

void check_row_kernels(const PackKernels<6>* k) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Simulator<6> sim(test::scene(test::stewart));
  Data<6> da(sim.model()), db(sim.model());
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 6, 6> A, inv_a, inv_b;
    for (int i = 0; i < 36; ++i) A(i) = u(rng);
    if (trial % 10 == 0) A.row(trial % 6).setZero();  // singular: both 0
    const double ra = SmallLU<double, 6>::invert(A, inv_a), rb = k->invert(A, inv_b);
    ASSERT_EQ(ra, rb);
    if (ra > 0.0) {
      ASSERT_TRUE((inv_a.array() == inv_b.array()).all()) << trial;
    }
    for (int i = 0; i < 30 * 6; ++i) da.G_up(i) = db.G_up(i) = u(rng);
    da.G_ua = db.G_ua = A;
    ictm_first_order_mechanism(da);
    k->first_order_mechanism(db);
    ASSERT_EQ(da.rcond_mech, db.rcond_mech);
    if (da.rcond_mech > 0.0) {
      ASSERT_TRUE((da.G_au.array() == db.G_au.array()).all());
      ASSERT_TRUE((da.G_ap.array() == db.G_ap.array()).all());
    }
    // eqs 13-14 from random terms, a partition away from the actuated joints too
    for (int r = 0; r < 6; ++r) {
      da.indep[r] = db.indep[r] = trial % 2 ? sim.model().chains[r].actuated : (r + trial) % 6;
      for (int i = 0; i < 36; ++i) da.M[r](i) = db.M[r](i) = u(rng);
      for (int i = 0; i < 6; ++i) da.C[r][i] = db.C[r][i] = u(rng);
    }
    for (int i = 0; i < 30; ++i) da.Gd_p[i] = db.Gd_p[i] = u(rng);
    db.G_ap = da.G_ap;
    for (int i = 0; i < 36; ++i) da.I_aa(i) = db.I_aa(i) = u(rng);
    for (int i = 0; i < 6; ++i) da.C_a[i] = db.C_a[i] = u(rng);
    for (int r = 0; r < 6; ++r) detail::add_chain_terms(sim.model(), da, r, sim.model().chains[r].n_massive);
    k->closed_chain(sim.model(), db);
    ASSERT_TRUE((da.I_aa.array() == db.I_aa.array()).all()) << trial;
    ASSERT_TRUE((da.C_a.array() == db.C_a.array()).all()) << trial;
  }
}

// Which mechanisms get a pack: chains alike by their data, whatever their names.
TEST(ChainPack, OnlyChainsAlikeArePacked) {
  const PackIsa isa = isas_here().empty() ? PackIsa::Off : isas_here().back();
  if (isa == PackIsa::Off) {
    std::printf("no AVX2 on this CPU: nothing is packed\n");
    EXPECT_EQ(pack_kernels<6>(PackIsa::Avx2), nullptr);
    return;
  }
  Simulator<6> stewart(test::scene(test::stewart));
  const MechanismDesc& base = stewart.scene().mechanism;
  EXPECT_NE(build_model<6>(base, pack_kernels<6>(isa)).pack, nullptr);
  EXPECT_EQ(build_model<6>(base).pack, nullptr);
  MechanismDesc renamed = base;  // names do not matter
  for (ChainDesc& c : renamed.chains) c.name += "_x";
  EXPECT_NE(build_model<6>(renamed, pack_kernels<6>(isa)).pack, nullptr);
  MechanismDesc axis = base;  // one leg's first joint about another axis
  axis.chains[3].joints[0].axis = Eigen::Vector3d::UnitY();
  EXPECT_EQ(build_model<6>(axis, pack_kernels<6>(isa)).pack, nullptr);
  MechanismDesc kind = base;  // one leg's slider a revolute
  kind.chains[1].joints[2].type = JointType::Revolute;
  EXPECT_EQ(build_model<6>(kind, pack_kernels<6>(isa)).pack, nullptr);
  MechanismDesc body = base;  // one leg's upper body on another link
  body.chains[4].bodies[1].link = 1;
  EXPECT_EQ(build_model<6>(body, pack_kernels<6>(isa)).pack, nullptr);
  MechanismDesc wrist = base;  // no spherical joint in any leg: SmallLU's pivoting, one chain at a time
  for (ChainDesc& c : wrist.chains) c.joints[4].origin.p = Eigen::Vector3d(0.0, 0.0, 0.01);
  EXPECT_EQ(build_model<6>(wrist, pack_kernels<6>(isa)).pack, nullptr);
  MechanismDesc frames = base;  // another base frame per leg only: packed (the general product)
  frames.chains[2].joints[1].origin.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Model<6> mixed = build_model<6>(frames, pack_kernels<6>(isa)), one = build_model<6>(frames);
  ASSERT_NE(mixed.pack, nullptr);
  // the same arithmetic at a state off the home pose's symmetry (not closed
  // for that mechanism, which does not matter here)
  Data<6> da(one), db(mixed);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  PhiVector<6> phi = stewart.phi();
  for (int i = 0; i < 36; ++i) phi[i] += u(rng);
  const JointVector<6> qd = test::random_vector<6>(rng, 0.5), tau = test::random_vector<6>(rng, 5.0);
  ConstraintSettings cs;
  forward_dynamics(one, da, cs, stewart.scene().gravity, phi, qd, tau);
  forward_dynamics(mixed, db, cs, stewart.scene().gravity, phi, qd, tau);
  ASSERT_TRUE(db.packed);
  EXPECT_LT(relative_gap(db.G_ap, da.G_ap), kAgreement);
  EXPECT_LT(relative_gap(db.I_aa, da.I_aa), kAgreement);
  EXPECT_LT(relative_gap(db.C_a, da.C_a), kAgreement);
}

// At a chain's full extension (ICTM's algorithmic singularity) the packed
// evaluation gives way: one chain at a time, which falls back to HOCM and
// counts it, exactly as without the pack.
TEST(ChainPack, GivesWayAtAChainExtension) {
  Simulator<3> sim(test::scene("shoulder-coast"));
  if (!sim.model().pack) {
    std::printf("no chain pack on this CPU\n");
    EXPECT_TRUE(isas_here().empty());
    return;
  }
  const PhiVector<3> phi = test::chain0_straight(sim);
  const Model<3> one = build_model<3>(sim.scene().mechanism);
  Data<3> da(one), db(sim.model());
  const JointVector<3> qd(0.3, -0.2, 0.1), tau(1.0, -2.0, 0.5);
  ConstraintSettings cs;
  forward_dynamics(one, da, cs, sim.scene().gravity, phi, qd, tau);
  forward_dynamics(sim.model(), db, cs, sim.scene().gravity, phi, qd, tau);
  EXPECT_TRUE(da.fell_back);
  EXPECT_TRUE(db.fell_back);
  EXPECT_FALSE(db.packed);
  EXPECT_EQ(db.fallbacks, 1);
  EXPECT_EQ(db.evaluations, 1);
  EXPECT_TRUE((da.qdd_a.array() == db.qdd_a.array()).all());
  EXPECT_EQ(da.rcond_chain_min, db.rcond_chain_min);
}

TEST(ChainPack, StewartMatchesOneChainAtATime) { compare_on<6>("stewart-track"); }
TEST(ChainPack, HexapodMatchesOneChainAtATime) { compare_on<6>("hexapod-track"); }
TEST(ChainPack, ShoulderMatchesOneChainAtATime) { compare_on<3>("shoulder-track"); }
TEST(ChainPack, PlanarRprMatchesOneChainAtATime) { compare_on<3>("rpr-track"); }
TEST(ChainPack, OffsetCentresOfMassMatchOneChainAtATime) {
  compare_on<6>(load_scene(test::data_path("stewart-offset-track")), "stewart-offset-track");
  compare_on<3>(load_scene(test::data_path("shoulder-offset-track")), "shoulder-offset-track");
}

}  // namespace
}  // namespace loopsim
