// chain_pack.hpp: the per-chain stages run on the chains side by side in SIMD
// lanes against the same stages one chain at a time, on every mechanism and
// every instruction set this CPU has; which mechanisms get a pack.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "fixtures.hpp"
#include "sim/observables.hpp"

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

template <int N>
void compare_on(const char* scene_name, bool from_tests_data = false) {
  Simulator<N> sim(from_tests_data ? load_scene(test::data_path(scene_name)) : test::scene(scene_name));
  const MechanismDesc& desc = sim.scene().mechanism;
  const Model<N> one = build_model<N>(desc, PackIsa::Off);
  ASSERT_EQ(one.pack, nullptr);
  const Eigen::Vector3d g = sim.scene().gravity;
  for (PackIsa isa : isas_here()) {
    SCOPED_TRACE(std::string(scene_name) + " " + pack_isa_name(isa));
    const Model<N> packed = build_model<N>(desc, isa);
    ASSERT_NE(packed.pack, nullptr);
    Data<N> da(one), db(packed);
    std::mt19937 rng(11);
    ConstraintSettings cs;
    double worst = 0.0;
    const char* worst_what = "";
    for (int trial = 0; trial < 25; ++trial) {
      const PhiVector<N> phi = test::random_closed_state(sim, rng, 0.12);
      const JointVector<N> qd = test::random_vector<N>(rng, 1.5), tau = test::random_vector<N>(rng, 20.0);
      // the partition away from the actuated joints too: the rows land where Data says
      if (trial % 3 == 2)
        for (int r = 0; r < N; r += 2) da.indep[r] = db.indep[r] = (one.chains[r].actuated + 1) % N;
      else
        da.indep = db.indep = sim.data().indep;
      forward_dynamics(one, da, cs, g, phi, qd, tau);
      forward_dynamics(packed, db, cs, g, phi, qd, tau);
      ASSERT_FALSE(da.packed);
      ASSERT_TRUE(db.packed) << "trial " << trial;
      ASSERT_FALSE(db.fell_back);
      auto note = [&](const char* what, double gap) {
        if (gap > worst) { worst = gap; worst_what = what; }
      };
      // qdd_a by its residual in the one-chain system: a badly conditioned
      // [I_aa] (a partition far from the actuated joints) amplifies rounding
      const JointVector<N> residual = da.I_aa * (db.qdd_a - da.qdd_a);
      note("qdd_a", residual.cwiseAbs().maxCoeff() / std::max(1.0, (tau - da.C_a).cwiseAbs().maxCoeff()));
      note("I_aa", relative_gap(db.I_aa, da.I_aa));
      note("C_a", relative_gap(db.C_a, da.C_a));
      note("G_ap", relative_gap(db.G_ap, da.G_ap));
      note("G_au", relative_gap(db.G_au, da.G_au));
      note("Gd_p", relative_gap(db.Gd_p, da.Gd_p));
      note("H_a", relative_gap(db.H_a, da.H_a));
      note("V_p", relative_gap(db.V_p, da.V_p));
      for (int r = 0; r < N; ++r) {
        note("M", relative_gap(db.M[r], da.M[r]));
        note("C", relative_gap(db.C[r], da.C[r]));
      }
      note("rcond_chain_min", std::abs(db.rcond_chain_min - da.rcond_chain_min) / da.rcond_chain_min);
      note("rcond_mech", std::abs(db.rcond_mech - da.rcond_mech) / da.rcond_mech);
      const double ea = potential_energy(one, da, g), eb = potential_energy(packed, db, g);
      note("potential energy", std::abs(ea - eb) / std::max(1.0, std::abs(ea)));
      EXPECT_EQ(da.evaluations, db.evaluations);
    }
    EXPECT_LT(worst, kAgreement) << worst_what;
    std::printf("%s %s: largest relative difference %.2e (%s) over 25 states\n", scene_name, pack_isa_name(isa), worst,
                worst_what);
  }
}

// The mechanism-level kernels (a row per register) do SmallLU::invert's and
// the double product's operations element by element: the same bits.
TEST(ChainPack, RowKernelsGiveTheSameBitsAsTheDoubleCode) {
  const PackKernels<6>* k = pack_kernels<6>(PackIsa::Avx512);
  if (!k || !k->invert) {
    std::printf("no AVX-512 on this CPU: the row kernels are not used here\n");
    EXPECT_TRUE(!k || k->isa != PackIsa::Avx512);
    return;
  }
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
    if (ra > 0.0) ASSERT_TRUE((inv_a.array() == inv_b.array()).all()) << trial;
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

TEST(ChainPack, StewartMatchesOneChainAtATime) { compare_on<6>("stewart-track"); }
TEST(ChainPack, HexapodMatchesOneChainAtATime) { compare_on<6>("hexapod-track"); }
TEST(ChainPack, ShoulderMatchesOneChainAtATime) { compare_on<3>("shoulder-track"); }
TEST(ChainPack, PlanarRprMatchesOneChainAtATime) { compare_on<3>("rpr-track"); }

struct Shell {
  int code = -1;
  std::string out;
};
Shell shell(const std::string& cmd) {
  Shell r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::vector<double>> read_platform(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<int> cols;
  std::stringstream hs(line);
  std::string name;
  for (int c = 0; std::getline(hs, name, ','); ++c)
    if (name == "platform.x" || name == "platform.y" || name == "platform.z") cols.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> all;
    for (std::string v; std::getline(ls, v, ',');) all.push_back(std::stod(v));
    std::vector<double> row;
    for (int c : cols) row.push_back(all.at(c));
    rows.push_back(row);
  }
  return rows;
}

// The shipped binary with and without the pack: the same trajectory to
// rounding, `simd=` says which ran, and a bad LOOPSIM_SIMD is refused.
TEST(ChainPack, SimulateWithAndWithoutThePackAgree) {
  const std::string scene = test::scene_path(test::stewart), dir = ::testing::TempDir();
  const std::string bin = LOOPSIM_BIN;
  const Shell off = shell("LOOPSIM_SIMD=off " + bin + " simulate " + scene + " --duration 1 --out " + dir + "off.csv");
  ASSERT_EQ(off.code, 0) << off.out;
  EXPECT_NE(off.out.find("simd=off"), std::string::npos) << off.out;
  const Shell on = shell(bin + " simulate " + scene + " --duration 1 --out " + dir + "on.csv");
  ASSERT_EQ(on.code, 0) << on.out;
  const PackKernels<6>* k = pack_kernels<6>(default_pack_isa());
  EXPECT_NE(on.out.find(std::string("simd=") + (k ? pack_isa_name(k->isa) : "off")), std::string::npos) << on.out;
  const auto a = read_platform(dir + "off.csv"), b = read_platform(dir + "on.csv");
  ASSERT_EQ(a.size(), 1001u);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[i][c] - b[i][c]));
  EXPECT_LT(worst, 1e-12);
  std::printf("stewart-track 1 s: platform position with and without the pack within %.2e m\n", worst);
  const Shell bad = shell("LOOPSIM_SIMD=sse9 " + bin + " simulate " + scene + " --duration 0.01 --out " + dir + "bad.csv");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("LOOPSIM_SIMD"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("sse9"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace loopsim
