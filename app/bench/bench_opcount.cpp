// Operation counts (bench_opcount.hpp): the counting scalar run through the
// same templated kinematics, SmallLU and HOCM/ICTM code as the simulation.
#include "app/bench/bench_opcount.hpp"

#include <cstdio>
#include <sstream>

#include "app/cli.hpp"
#include "sim/step/simulator.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

using C = Counted;
using D1 = Dual<C>;
using D2 = Dual<D1>;

template <int N>
struct Counter {
  const Model<N>& model;
  Data<N, C> d;
  MethodOps out;
  OpScope scope;
  explicit Counter(const Model<N>& m) : model(m), d(m) {}
  void mark(const std::string& name, bool paper, bool per_chain = false) {
    out.steps.push_back({name, paper, per_chain, scope.counts()});
    scope.reset();
  }
};

template <int N>
void positions(Counter<N>& c, const PhiVector<N>& phi) {
  for (int r = 0; r < N; ++r) {
    const Eigen::Matrix<C, N, 1> q = phi.template segment<N>(r * N).template cast<C>();
    chain_frames<C, N>(c.model.chains[r], q, c.d.frames[r]);
  }
  c.mark("forward kinematics (all chains)", false);
  for (int r = 0; r < N; ++r) chain_jacobian(c.model.chains[r], c.d.frames[r], c.d.motion[r], c.d.J[r]);
  c.mark("chain Jacobians [rG_phi^u] (eq 2)", false);
}

// phi_dot = [G_a^phi] phi_a_dot (eq 48) and H of every chain (eq 3).
template <int N>
void velocities(Counter<N>& c, const JointVector<N>& qd_a) {
  const Eigen::Matrix<C, N, 1> qd = qd_a.template cast<C>();
  const Eigen::Matrix<C, Dims<N>::NP, 1> qd_p = c.d.G_ap.lazyProduct(qd);
  for (int r = 0; r < N; ++r)
    for (int j = 0; j < N; ++j)
      c.d.phid[Model<N>::phi_index(r, j)] = j == c.d.indep[r] ? qd[r] : qd_p[c.d.passive_index(r, j)];
  c.mark("phi_dot = [G_a^phi] phi_a_dot (eq 48)", false);
  for (int r = 0; r < N; ++r)
    chain_velocity(c.d.frames[r], c.d.phid.template segment<N>(r * N), c.d.motion[r], c.d.H[r]);
  c.mark("velocity products H (eq 3)", false);
}

// [G_a^p] = [A]^-1 [B] by one LU of [A] and N_a solves, then [G_a^u] (eq 53):
// the same for HOCM (eq 29) and PCDM (eq 18, [A] = [df/dp], [B] = -[df/da]).
template <int N>
void lu_first_order_steps(Counter<N>& c, const char* factorize, const char* solve, const char* external) {
  auto& d = c.d;
  d.luA.compute(d.A);
  c.mark(factorize, true);
  d.G_ap = d.B;
  d.luA.solve_in_place(d.G_ap);
  c.mark(solve, true);
  external_first_order(c.model, d);
  c.mark(external, false);
}

template <int N>
void hocm_steps(Counter<N>& c) {
  hocm_assemble(c.d);
  c.mark("assemble [A], [B] (eq 27)", false);
  lu_first_order_steps(c, "[A]^-1: LU factorization of [A]", "[A]^-1 [B] (eq 29)", "[G_a^u] = [1G_phi^u][1G_a] (eq 53)");
}

template <int N>
void hocm_steps2(Counter<N>& c) {
  auto& d = c.d;
  for (int r = 1; r < N; ++r) d.Gd_p.template segment<N>((r - 1) * N) = d.H[r] - d.H[0];
  c.mark("Q (eq 32)", true);
  d.luA.solve_in_place(d.Gd_p);
  c.mark("[A]^-1 Q (eq 33)", true);
  external_second_order(c.model, d);
  c.mark("H_a (eq 55)", false);
}

template <int N>
void ictm_steps(Counter<N>& c) {
  auto& d = c.d;
  for (int r = 0; r < N; ++r) {
    chain_jacobian_inverse(c.model.chains[r], d.frames[r], d.J[r], d.Jinv[r]);
    const int k = d.indep[r];
    for (int j = 0; j < N; ++j) {
      if (j == k) d.G_ua.row(r) = d.Jinv[r].row(j);
      else d.G_up.row(d.passive_index(r, j)) = d.Jinv[r].row(j);
    }
  }
  c.mark("N_L chain inversions [rG_phi^u]^-1 (eq 34)", true, true);
  small_inverse<C, N>(d.G_ua, d.G_au);
  c.mark("[G_u^a]^-1 (eq 41)", true);
  d.G_ap.noalias() = d.G_up.lazyProduct(d.G_au);
  c.mark("[G_u^p][G_u^a]^-1 (eq 45)", true);
}

template <int N>
void ictm_steps2(Counter<N>& c) {
  auto& d = c.d;
  for (int r = 0; r < N; ++r) {
    const Eigen::Matrix<C, N, 1> V = -(d.Jinv[r] * d.H[r]);
    const int k = d.indep[r];
    for (int j = 0; j < N; ++j) {
      if (j == k) d.V_a[r] = V[j];
      else d.V_p[d.passive_index(r, j)] = V[j];
    }
  }
  c.mark("rV = -[rG_u^phi] H_r (eq 36)", false, true);
  d.Gd_p = d.V_p;
  d.Gd_p.noalias() -= d.G_ap.lazyProduct(d.V_a);
  c.mark("eq 46: V_p - [G_a^p] V_a", true);
  d.H_a.noalias() = -(d.G_au * d.V_a);
  c.mark("H_a = -[G_a^u] V_a (eq 41)", false);
}

// PCDM: the production functions of pcdm.hpp, step by step.
template <int N>
void pcdm_steps(Counter<N>& c, const PhiVector<N>& phi) {
  pcdm_constraint_jacobian(c.model, c.d, phi);
  c.mark("[df/dphi]: N_phi dual-number FK passes + residuals (eq 16)", false);
  lu_first_order_steps(c, "[df/dp]^-1: LU factorization", "-[df/dp]^-1 [df/da] (eq 18)", "[G_a^u] (eq 53)");
}

template <int N>
void pcdm_steps2(Counter<N>& c, const PhiVector<N>& phi) {
  auto& d = c.d;
  pcdm_constraint_curvature(c.model, d, phi);
  c.mark("phi_dot^T [d2f/dphi2] phi_dot: N_L nested-dual FK passes (eq 20)", false);
  d.Gd_p = -d.Gd_p;
  d.luA.solve_in_place(d.Gd_p);
  c.mark("[df/dp]^-1 (...) (eq 20)", true);
  external_second_order(c.model, d);
  c.mark("H_a (eq 55)", false);
}

// The totals of o's steps: everything, the loop-constraint method alone, the
// paper's steps, and those with the per-chain steps counted once.
template <int N>
void sum_steps(MethodOps& o) {
  for (const OpStep& s : o.steps) {
    o.everything += s.ops;
    const bool kin = s.name.rfind("forward kinematics", 0) == 0 || s.name.rfind("chain Jacobians", 0) == 0 ||
                     s.name.rfind("phi_dot =", 0) == 0 || s.name.rfind("velocity products", 0) == 0;
    if (!kin) o.loop_only += s.ops;
    if (s.paper) {
      o.paper_steps += s.ops;
      OpCounts one = s.ops;
      if (s.per_chain) { one.add /= N; one.mul /= N; one.div /= N; one.sqrt /= N; one.trig /= N; }
      o.paper_parallel += one;
    }
  }
}

// The production functions themselves, on a fresh workspace: their count
// without the kinematics.
template <int N>
OpCounts production_count(const Model<N>& model, const PhiVector<N>& phi, const JointVector<N>& qd_a, Method m) {
  Counter<N> p(model);
  positions(p, phi);
  OpScope s;
  if (m == Method::Hocm) hocm_first_order(model, p.d);
  else if (m == Method::Ictm) ictm_first_order(model, p.d, 1e-6);
  else pcdm_first_order(model, p.d, phi);
  p.scope.reset();
  velocities(p, qd_a);
  const OpCounts kin = p.out.steps.back().ops + p.out.steps[p.out.steps.size() - 2].ops;
  OpScope s2;
  if (m == Method::Hocm) hocm_second_order(model, p.d);
  else if (m == Method::Ictm) ictm_second_order(model, p.d);
  else pcdm_second_order(model, p.d, phi);
  (void)s2;
  return s.counts() - kin;
}

// The paper's figures (Tables 1 and 2) for method m, and the factorizations we do.
template <int N>
void paper_figures(const Model<N>& model, Method m, MethodOps& o) {
  constexpr int n = N, np = Dims<N>::NP;
  char buf[160];
  const double n3 = double(n) * n * n, np3 = double(np) * np * np;
  if (m == Method::Hocm) {
    std::snprintf(buf, sizeof buf, "1 LU %dx%d", np, np);
    o.factorizations = buf;
    o.paper_mul = np3 + double(np) * np * n + double(np) * np;
    o.paper_add = np3 / 2 + double(np) * n * (np - 1) + double(np) * (N - 1) + double(np) * (np - 1);
    o.paper_mul_par = o.paper_mul;
    o.paper_add_par = o.paper_add;
    std::snprintf(buf, sizeof buf, "one %dx%d", np, np);
    o.paper_factorizations = buf;
  } else if (m == Method::Ictm) {
    int blocks = 0;
    for (const ChainModel<N>& ch : model.chains) blocks += ch.wrist >= 0 ? 1 : 0;
    if (blocks > 0)
      std::snprintf(buf, sizeof buf, "%d by 3x3 blocks (spherical wrist), %d Gauss-Jordan %dx%d", blocks,
                    N + 1 - blocks, n, n);
    else if (n == 3)
      std::snprintf(buf, sizeof buf, "%d by cofactors 3x3", N + 1);
    else
      std::snprintf(buf, sizeof buf, "%d Gauss-Jordan %dx%d", N + 1, n, n);
    o.factorizations = buf;
    o.paper_mul = N * n3 + n3 + double(np) * n * n + double(np) * n;
    o.paper_add = N * n3 / 2 + n3 / 2 + double(np) * n * (n - 1) + double(np) * n;
    o.paper_mul_par = o.paper_mul - (N - 1) * n3;
    o.paper_add_par = o.paper_add - (N - 1) * n3 / 2;
    std::snprintf(buf, sizeof buf, "%d of %dx%d", N + 1, n, n);
    o.paper_factorizations = buf;
  } else {
    std::snprintf(buf, sizeof buf, "1 LU %dx%d", np, np);
    o.factorizations = buf;
    o.paper_factorizations = "(not in Table 1)";
  }
}

template <int N>
MethodOps count_one(const Model<N>& model, const PhiVector<N>& phi, const JointVector<N>& qd_a, Method m,
                    const std::string& mech) {
  Counter<N> c(model);
  c.out.mechanism = mech;
  c.out.n = N;
  c.out.method = method_name(m);
  c.scope.reset();
  positions(c, phi);
  switch (m) {
    case Method::Hocm: hocm_steps(c); break;
    case Method::Ictm: ictm_steps(c); break;
    case Method::Pcdm: pcdm_steps(c, phi); break;
  }
  velocities(c, qd_a);
  switch (m) {
    case Method::Hocm: hocm_steps2(c); break;
    case Method::Ictm: ictm_steps2(c); break;
    case Method::Pcdm: pcdm_steps2(c, phi); break;
  }
  MethodOps& o = c.out;
  sum_steps<N>(o);
  o.checked_total = production_count(model, phi, qd_a, m);
  paper_figures(model, m, o);
  return o;
}

template <int N>
void count_scene(const std::string& path, const std::string& mech, std::vector<MethodOps>& out) {
  Scene s = load_scene(path);
  s.solver.method = Method::Hocm;
  Simulator<N> sim(s, cli::simd_from_environment());
  for (int i = 0; i < 100; ++i) sim.step();  // a moving, closed state
  for (Method m : {Method::Hocm, Method::Ictm, Method::Pcdm})
    out.push_back(count_one<N>(sim.model(), sim.phi(), sim.qd_a(), m, mech));
}

// Why the figures differ from the paper's (the end of the report).
const char* const kWhyDifferent = R"(
Why the figures differ from the paper's:
- Inversions. The paper costs an n x n inversion as n^3 mults and n^3/2 adds.
  HOCM never forms [A]^-1: it LU-factorizes [A] once (about n^3/3 mults and
  n^3/3 adds, plus n divisions for the pivots' reciprocals) and solves with the
  factors, [A]^-1 [B] as N_a forward/back substitutions (about N_p^2 N_a each
  of mults and adds) and [A]^-1 Q as one. That is why our HOCM paper-step
  counts are well below 360 / 33300 mults although the method is the same.
  ICTM needs explicit inverses (their rows are regrouped into [G_u^a] and
  [G_u^p]). SmallLU::invert is an in-place Gauss-Jordan elimination that
  never operates on a known 0 or 1: per pivot n - 1 scalings of the pivot
  row, and on each other row n - 1 multiply-subtracts and one product for
  the pivot column, n^3 - n mults and n (n - 1)^2 adds in all (24 / 12 for
  3x3, 210 / 150 for 6x6). A Stewart leg ends in a spherical joint (three
  revolutes meeting at one point, found from the mechanism data): moving its
  twist to that point makes its Jacobian block triangular, and it is inverted
  by two 3x3 cofactor inverses and four 3x3 products (sim/algorithm/chain_inverse.hpp):
  177 / 115 and 2 divisions per leg instead of 210 / 150 and 6, so the six
  leg inversions count 1062 / 690 (was 1260 / 900) and Stewart ICTM's paper
  steps 2532 / 1920 (was 2730 / 2130), below Table 1's 2772 / 1836 in mults;
  the forward kinematics also drops from 1110 / 630 to 732 / 360, joint
  frames that are signed permutations being applied as column moves and
  the first joint frame, on the base, taken from the model as it is (on
  the shoulder from 306 / 189 to 189 / 99: also no product with a platform
  frame that turns nothing, and joint offsets along one axis as one
  scaled column). The
  planar chains and the planar [G_u^a] are 3x3: inverted by cofactors
  (30 mults, 11 adds, 1 division each, sim/algorithm/chain_inverse.hpp) instead of
  Gauss-Jordan's 24 / 12 / 3; more mults, but no pivot search, row swaps or
  dependent divisions, and a quarter of the time. The shoulder's ICTM steps
  therefore count 192 / 98 against Table 1's 180 / 108. Every other ICTM step ([G_u^p][G_u^a]^-1:
  N_p N_j^2 / N_p N_j (N_j - 1); eq 46: N_p N_a / N_p N_a) matches the paper
  term for term, so our ICTM is at or below the paper's multiplications; its
  additions exceed the paper's only by the inversions', since the paper's
  n^3/2 adds per inversion is below what an explicit Gauss-Jordan inverse
  takes (n (n - 1)^2).
- Zeros and symmetry. No step exploits the block sparsity of [A] (for the
  Stewart platform 30x30 with only 5 nonzero 6x6 blocks per block column
  pair): the dense LU fills it in, as the paper assumes. Eigen's products
  multiply every entry, zeros included; the Jacobian's constant zero rows are
  not skipped either.
- Additions in a product. An inner product of length k takes k mults and
  k - 1 adds, as the paper counts; a subtraction from an existing vector (Q,
  eq 46) adds one add per entry, which the paper counts once as N_p N_a.
- Not in the paper's figures (in our 'everything' column): the forward
  kinematics (the only sines and cosines), the chain Jacobians, the joint
  rates phi_dot = [G_a^phi] phi_a_dot, the velocity products H, ICTM's V
  terms and H_a, HOCM's external [G_a^u] (eq 53) and H_a (eq 55). ICTM gets
  [G_a^u] for free (it is the inverse it needs anyway); HOCM pays one N x N
  product for it.
- PCDM (not in Table 1) differentiates the forward kinematics with dual
  numbers: N_phi first-order passes, each from its seeded joint to the chain
  end (the links before it do not depend on that joint), and N_L
  second-order passes over whole chains; a dual multiplication costs 3
  multiplications, a nested one 9. Its counts come from the production
  pcdm.hpp run with Dual<Counted> and Dual<Dual<Counted>>.
- The conditioning estimates (SmallLU::rcond, the 1-norm condition of
  Gauss-Jordan) run on plain doubles and are not counted; neither are
  comparisons, pivot searches or row swaps.
- Parallel: the paper counts the N_L chain inversions of ICTM once when the
  chains run in parallel; 'ours, parallel' does the same (the per-chain step
  divided by N_L). HOCM has no per-chain parallel step.
)";

std::string fmt_ops(const OpCounts& c) {
  char b[96];
  std::snprintf(b, sizeof b, "%ld / %ld", c.mul, c.add);
  return b;
}
std::string fmt_extra(const OpCounts& c) {
  char b[96];
  std::snprintf(b, sizeof b, "%ld / %ld / %ld", c.div, c.sqrt, c.trig);
  return b;
}

}  // namespace

std::vector<MethodOps> count_operations(const std::string& assets_dir) {
  std::vector<MethodOps> out;
  count_scene<3>(assets_dir + "/scenes/shoulder-track.json", "shoulder", out);
  count_scene<6>(assets_dir + "/scenes/stewart-track.json", "stewart", out);
  return out;
}

std::string op_count_report(const std::vector<MethodOps>& ops) {
  std::ostringstream os;
  os << "Multiplications / additions (subtractions included) to produce G_a^phi and (Gdot_a^phi qdot_a), "
        "counted by running the simulation's templated code with a counting scalar.\n\n";
  os << "| mechanism | method | paper: Table 1 | ours, paper's steps | paper, parallel | ours, parallel "
        "| ours, loop-constraint method | ours, everything (incl. FK, Jacobians, H) | div / sqrt / trig (everything) "
        "| inversions: paper (Table 2) | ours |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodOps& m : ops) {
    char paper[64], par[64];
    if (m.method == "pcdm") {
      std::snprintf(paper, sizeof paper, "-");
      std::snprintf(par, sizeof par, "-");
    } else {
      std::snprintf(paper, sizeof paper, "%g / %g", m.paper_mul, m.paper_add);
      std::snprintf(par, sizeof par, "%g / %g", m.paper_mul_par, m.paper_add_par);
    }
    os << "| " << m.mechanism << " | " << m.method << " | " << paper << " | " << fmt_ops(m.paper_steps) << " | " << par
       << " | " << fmt_ops(m.paper_parallel) << " | " << fmt_ops(m.loop_only) << " | " << fmt_ops(m.everything) << " | "
       << fmt_extra(m.everything) << " | " << m.paper_factorizations << " | " << m.factorizations << " |\n";
  }
  os << "\nStep by step (mults / adds / divs; * = a step the paper counts):\n\n";
  os << "| mechanism | method | step | mults | adds | divs |\n|---|---|---|---|---|---|\n";
  for (const MethodOps& m : ops)
    for (const OpStep& s : m.steps)
      os << "| " << m.mechanism << " | " << m.method << " | " << (s.paper ? "* " : "") << s.name << " | " << s.ops.mul
         << " | " << s.ops.add << " | " << s.ops.div << " |\n";
  os << "\nCheck: the production functions (hocm_/ictm_first_order + second_order) run as a whole count\n\n";
  for (const MethodOps& m : ops)
    if (m.method != "pcdm") {
      const OpCounts mine = m.loop_only;
      os << "- " << m.mechanism << " " << m.method << ": " << fmt_ops(m.checked_total) << " (divs " << m.checked_total.div
         << "), step sum " << fmt_ops(mine) << (mine == m.checked_total ? " (equal)" : " (DIFFERENT)") << "\n";
    }
  os << kWhyDifferent;
  return os.str();
}

}  // namespace loopsim
