// The chain-pack kernels (chain_pack.hpp) for W lanes, included once by each
// per-ISA translation unit (chain_pack_avx2.cpp, chain_pack_avx512.cpp),
// which compiles them with its own instruction set. Everything here is in an
// unnamed namespace: no function compiled for one instruction set can stand
// in for another's (tests/check_isa_objects.cmake checks the objects).
//
// The stages call the generic one-chain code (chain_kinematics.hpp,
// chain_inverse.hpp, chain_dynamics.hpp) with S = Lanes<W> and a chain whose
// parameters are lanes too (PackChain): per-joint choices (joint type, axis
// index, the shortcuts for R0, t0 and R_end) must then be the same in every
// lane. Where chains differ only in a shortcut (one chain's R0 is the
// identity, another's is not) the pack takes the general product, whose
// result is the same bits (products with 0 and +-1, sums with 0, are exact).
#pragma once

#include <cmath>
#include <new>

#include "sim/algorithm/chain_dynamics.hpp"
#include "sim/algorithm/chain_inverse.hpp"
#include "sim/pack/lanes.hpp"

namespace loopsim {
namespace {

template <int W>
struct PackJoint {
  using L = Lanes<W>;
  JointType type = JointType::Revolute;
  Mat3<L> R0;
  Vec3<L> t0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // the same in every lane (used when axis_index < 0)
  bool R0_identity = false;
  bool R0_permutation = false;
  std::array<int, 3> R0_column{0, 1, 2};
  std::array<double, 3> R0_sign{1.0, 1.0, 1.0};
  bool t0_zero = false;
  int t0_axis = -1;
  int axis_index = -1;
  L axis_sign = 1.0;
};

template <int W>
struct PackBody {
  using L = Lanes<W>;
  int link = 0;
  L mass = 0.0;
  Vec3<L> com;
  Mat3<L> inertia;
  bool inertia_diagonal = false;
};

// W chains, lane l holding chain chain[l] (the spare lanes of the last pack
// repeat its last chain, so they compute something finite and are ignored).
template <int N, int W>
struct PackChain {
  using L = Lanes<W>;
  std::array<PackJoint<W>, N> joints;
  Mat3<L> R_end;
  Vec3<L> t_end;
  bool R_end_identity = false;
  std::array<PackBody<W>, N> bodies;
  int n_bodies = 0;
  int n_massive = 0;
  int wrist = -1;
  std::array<int, W> chain{};
  int n_chains = 0;  // lanes in use
};

template <int N, int W>
struct PackModel {
  static constexpr int P = (N + W - 1) / W;  // packs
  std::array<PackChain<N, W>, P> packs;
};

template <int N, int W>
struct PackStage {
  using L = Lanes<W>;
  ChainFrames<L, N> f;
  ChainMotion<L, N> m;
  Eigen::Matrix<L, N, N> J, Jinv;
  Eigen::Matrix<L, N, 1> H;
};

template <int N, int W>
struct PackState {
  std::array<PackStage<N, W>, PackModel<N, W>::P> packs;
};

template <int N, int W>
const PackModel<N, W>& pack_model(const Model<N>& m) {
  static_assert(sizeof(PackModel<N, W>) <= PackBytes<N>::model, "PackBytes<N>::model too small");
  return *std::launder(reinterpret_cast<const PackModel<N, W>*>(m.pack_model.data()));
}
template <int N, int W>
PackState<N, W>& pack_state(Data<N, double>& d) {
  static_assert(sizeof(PackState<N, W>) <= PackBytes<N>::state, "PackBytes<N>::state too small");
  static_assert(alignof(PackState<N, W>) <= 64, "pack state alignment");
  return *std::launder(reinterpret_cast<PackState<N, W>*>(d.pack_state.data()));
}

// One value of every lane's chain from per-chain storage.
template <int W, class Get>
LOOPSIM_INLINE Lanes<W> gather(const std::array<int, W>& chain, Get get) {
  Lanes<W> x;
  for (int l = 0; l < W; ++l) x.set(l, get(chain[l]));
  return x;
}
template <int W, int R, int C, class Get>
void gather(const std::array<int, W>& chain, Eigen::Matrix<Lanes<W>, R, C>& out, Get get) {
  for (int i = 0; i < R; ++i)
    for (int k = 0; k < C; ++k) out(i, k) = gather<W>(chain, [&](int r) { return get(r)(i, k); });
}

// Row i of an N-column matrix in one register (spare lanes 0).
template <int W, class Mat>
LOOPSIM_INLINE Lanes<W> row_of(const Mat& A, int i) {
  Lanes<W> x;
  for (int j = 0; j < W; ++j) x.set(j, j < Mat::ColsAtCompileTime ? A(i, j) : 0.0);
  return x;
}

template <int N, int W>
bool prepare(Model<N>& model) {
  const ChainModel<N>& c0 = model.chains[0];
  static_assert(N == 3 || N == 6, "the packed inversions: 3 x 3, or 6 x 6 with a spherical joint");
  if (N == 6 && c0.wrist < 0) return false;
  // the chains alike: what selects code paths must be the same in every one
  for (const ChainModel<N>& c : model.chains) {
    if (c.n_bodies != c0.n_bodies || c.n_massive != c0.n_massive || c.wrist != c0.wrist) return false;
    for (int j = 0; j < N; ++j) {
      const JointModel &a = c.joints[j], &b = c0.joints[j];
      if (a.type != b.type || a.axis_index != b.axis_index) return false;
      if (a.axis_index < 0 && a.axis != b.axis) return false;
    }
    for (int b = 0; b < c.n_bodies; ++b)
      if (c.bodies[b].link != c0.bodies[b].link) return false;
  }
  PackModel<N, W>* pm = ::new (static_cast<void*>(model.pack_model.data())) PackModel<N, W>();
  for (int p = 0; p < PackModel<N, W>::P; ++p) {
    PackChain<N, W>& pc = pm->packs[p];
    pc.n_chains = std::min(W, N - p * W);
    for (int l = 0; l < W; ++l) pc.chain[l] = std::min(p * W + l, N - 1);
    auto all = [&](auto pred) {
      for (int l = 0; l < W; ++l)
        if (!pred(model.chains[pc.chain[l]])) return false;
      return true;
    };
    const auto& ch = pc.chain;
    for (int j = 0; j < N; ++j) {
      PackJoint<W>& pj = pc.joints[j];
      const JointModel& j0 = c0.joints[j];
      pj.type = j0.type;
      pj.axis = j0.axis;
      pj.axis_index = j0.axis_index;
      pj.axis_sign = gather<W>(ch, [&](int r) { return model.chains[r].joints[j].axis_sign; });
      gather<W>(ch, pj.R0, [&](int r) { return model.chains[r].joints[j].R0; });
      gather<W>(ch, pj.t0, [&](int r) { return model.chains[r].joints[j].t0; });
      pj.R0_identity = all([&](const ChainModel<N>& c) { return c.joints[j].R0_identity; });
      pj.R0_permutation = !pj.R0_identity && all([&](const ChainModel<N>& c) {
        const JointModel& jm = c.joints[j];
        return jm.R0_permutation && jm.R0_column == j0.R0_column && jm.R0_sign == j0.R0_sign;
      });
      pj.R0_column = j0.R0_column;
      pj.R0_sign = j0.R0_sign;
      pj.t0_zero = all([&](const ChainModel<N>& c) { return c.joints[j].t0_zero; });
      pj.t0_axis = all([&](const ChainModel<N>& c) { return c.joints[j].t0_axis == j0.t0_axis; }) ? j0.t0_axis : -1;
    }
    gather<W>(ch, pc.R_end, [&](int r) { return model.chains[r].R_end; });
    gather<W>(ch, pc.t_end, [&](int r) { return model.chains[r].t_end; });
    pc.R_end_identity = all([](const ChainModel<N>& c) { return c.R_end_identity; });
    pc.n_bodies = c0.n_bodies;
    pc.n_massive = c0.n_massive;
    pc.wrist = c0.wrist;
    for (int b = 0; b < c0.n_bodies; ++b) {
      PackBody<W>& pb = pc.bodies[b];
      pb.link = c0.bodies[b].link;
      pb.mass = gather<W>(ch, [&](int r) { return model.chains[r].bodies[b].mass; });
      gather<W>(ch, pb.com, [&](int r) { return model.chains[r].bodies[b].com; });
      gather<W>(ch, pb.inertia, [&](int r) { return model.chains[r].bodies[b].inertia; });
      pb.inertia_diagonal = all([&](const ChainModel<N>& c) { return c.bodies[b].inertia_diagonal; });
    }
  }
  return true;
}

// chain_jacobian_inverse for the two kinds of chain a pack takes: the 6 x 6
// by blocks around the spherical joint, the 3 x 3 by cofactors (SmallLU's
// pivoting branches per chain, so a chain that needs it stays unpacked).
template <int N, int W>
LOOPSIM_INLINE Lanes<W> jacobian_inverse(const PackChain<N, W>& c, PackStage<N, W>& st) {
  using L = Lanes<W>;
  if constexpr (N == 6) return wrist_block_invert<L>(st.J, c.wrist, Vec3<L>(st.f.o_P - st.f.p[c.wrist]), st.Jinv);
  else return small_inverse<L, N>(st.J, st.Jinv);
}

template <int N, int W>
double first_order(const Model<N>& model, Data<N, double>& d, const double* phi) {
  using L = Lanes<W>;
  const PackModel<N, W>& pm = pack_model<N, W>(model);
  PackState<N, W>& ps = pack_state<N, W>(d);
  sin_cos_all<Dims<N>::NPHI>(phi, d.sin_phi.data(), d.cos_phi.data());  // prismatic ones unused
  double worst = 1.0;
  for (int p = 0; p < PackModel<N, W>::P; ++p) {
    const PackChain<N, W>& c = pm.packs[p];
    PackStage<N, W>& st = ps.packs[p];
    std::array<L, N> q, s, co;
    for (int j = 0; j < N; ++j) {
      q[j] = gather<W>(c.chain, [&](int r) { return phi[r * N + j]; });
      s[j] = gather<W>(c.chain, [&](int r) { return d.sin_phi[r * N + j]; });
      co[j] = gather<W>(c.chain, [&](int r) { return d.cos_phi[r * N + j]; });
    }
    chain_frames<L, N>(c, q, st.f, JointTrigT<L>{s.data(), co.data()});
    chain_jacobian(c, st.f, st.m, st.J);
    const L rc = jacobian_inverse(c, st);  // eq 34
    for (int l = 0; l < c.n_chains; ++l) {
      const int r = c.chain[l];
      if (rc[l] < worst) worst = rc[l];
      const int k = d.indep[r];
      for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) {
          const double x = st.Jinv(j, i)[l];
          if (j == k) d.G_ua(r, i) = x;
          else d.G_up(d.passive_index(r, j), i) = x;
        }
      ChainFrames<double, N>& fr = d.frames[r];
      for (int i = 0; i < 3; ++i) {
        fr.o_P[i] = st.f.o_P[i][l];
        for (int m = 0; m < 3; ++m) fr.R_P(i, m) = st.f.R_P(i, m)[l];
      }
    }
  }
  return worst;
}

template <int N, int W>
void second_order(const Model<N>& model, Data<N, double>& d) {
  using L = Lanes<W>;
  const PackModel<N, W>& pm = pack_model<N, W>(model);
  PackState<N, W>& ps = pack_state<N, W>(d);
  for (int p = 0; p < PackModel<N, W>::P; ++p) {
    const PackChain<N, W>& c = pm.packs[p];
    PackStage<N, W>& st = ps.packs[p];
    Eigen::Matrix<L, N, 1> qd;
    for (int j = 0; j < N; ++j) qd[j] = gather<W>(c.chain, [&](int r) { return d.phid[r * N + j]; });
    chain_velocity(st.f, qd, st.m, st.H);
    const Eigen::Matrix<L, N, 1> V = -(st.Jinv * st.H);  // eq 36
    for (int l = 0; l < c.n_chains; ++l) {
      const int r = c.chain[l];
      const int k = d.indep[r];
      for (int j = 0; j < N; ++j) {
        if (j == k) d.V_a[r] = V[j][l];
        else d.V_p[d.passive_index(r, j)] = V[j][l];
      }
    }
  }
}

template <int N, int W>
void dynamics(const Model<N>& model, Data<N, double>& d, const double* gravity) {
  using L = Lanes<W>;
  const PackModel<N, W>& pm = pack_model<N, W>(model);
  PackState<N, W>& ps = pack_state<N, W>(d);
  const Vec3<L> g{L(gravity[0]), L(gravity[1]), L(gravity[2])};
  for (int p = 0; p < PackModel<N, W>::P; ++p) {
    const PackChain<N, W>& c = pm.packs[p];
    PackStage<N, W>& st = ps.packs[p];
    Eigen::Matrix<L, N, N> M;
    Eigen::Matrix<L, N, 1> C;
    std::array<Vec3<L>, N> com;
    chain_dynamics<L, N>(c, st.f, st.m, g, M, C, com.data());
    const int nm = c.n_massive;  // the rest of M and C is zero, in Data from the start
    for (int l = 0; l < c.n_chains; ++l) {
      const int r = c.chain[l];
      for (int i = 0; i < nm; ++i) {
        d.C[r][i] = C[i][l];
        for (int k = 0; k < nm; ++k) d.M[r](i, k) = M(i, k)[l];
      }
      for (int b = 0; b < c.n_bodies; ++b)
        for (int i = 0; i < 3; ++i) d.body_com[r][b][i] = com[b][i][l];
    }
  }
}

// The row kernels' vector width, whatever the chains' lanes: 8 (a row of the
// 6 x 6 matrices with two spare lanes).
constexpr int kRowLanes = 8;

// SmallLU::invert's Gauss-Jordan for double with each row of A in one vector: the same operations element by element, so the same bits.
// Returns the exact reciprocal 1-norm condition number, 0 when singular.
template <int N, int W>
double invert_by_rows(const Eigen::Matrix<double, N, N>& A, Eigen::Matrix<double, N, N>& inv) {
  static_assert(N <= W, "a row in one register");
  using L = Lanes<W>;
  alignas(64) double a[N][W] = {};  // row-major; the rows go through registers
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a[i][j] = A(i, j);
  std::array<int, N> piv;
  for (int k = 0; k < N; ++k) {
    int p = k;
    double best = std::abs(a[k][k]);
    for (int i = k + 1; i < N; ++i) {
      const double v = std::abs(a[i][k]);
      if (v > best) { best = v; p = i; }
    }
    if (!(best > 0.0)) return 0.0;
    piv[k] = p;
    const L row_p = L::load(a[p]);
    if (p != k) L::load(a[k]).store(a[p]);
    const double inv_pivot = 1.0 / row_p[k];
    const L pivot_row = (row_p * L(inv_pivot)).with(k, inv_pivot);  // entry k: 1 x inv_pivot
    pivot_row.store(a[k]);
    for (int i = 0; i < N; ++i) {
      if (i == k) continue;
      const double f = a[i][k];
      (L::load(a[i]).with(k, 0.0) - L(f) * pivot_row).store(a[i]);
    }
  }
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) inv(i, j) = a[i][j];
  for (int k = N - 1; k >= 0; --k)
    if (piv[k] != k) inv.col(k).swap(inv.col(piv[k]));
  return detail::reciprocal_condition(detail::norm1<double, N>(A), detail::norm1<double, N>(inv), true);
}

// [G_a^u] = [G_u^a]^-1 (eq 41) by invert_by_rows and [G_a^p] = [G_u^p][G_a^u]
// (eq 45) one row of [G_a^p] per register, summed over k in the order of
// the double product's.
template <int N, int W>
void first_order_mechanism(Data<N, double>& d) {
  using L = Lanes<W>;
  d.rcond_mech = invert_by_rows<N, W>(d.G_ua, d.G_au);
  std::array<L, N> g;  // rows of [G_a^u]
  for (int k = 0; k < N; ++k) g[k] = row_of<W>(d.G_au, k);
  for (int i = 0; i < Dims<N>::NP; ++i) {
    L row = L(d.G_up(i, 0)) * g[0];
    for (int k = 1; k < N; ++k) row += L(d.G_up(i, k)) * g[k];
    for (int j = 0; j < N; ++j) d.G_ap(i, j) = row[j];
  }
}

// detail::add_chain_terms for every chain (eqs 13-14, after
// closed_chain_platform_terms) with each row of [I_aa], of [rG_a] and of
// [rI*][rG_a], and C_a, in one register: its operations in its order.
template <int N, int W>
void closed_chain_rows(const Model<N>& model, Data<N, double>& d) {
  using L = Lanes<W>;
  std::array<L, N> I;
  for (int a = 0; a < N; ++a) I[a] = row_of<W>(d.I_aa, a);
  L Ca = row_of<W>(d.C_a.transpose(), 0);
  for (int r = 0; r < N; ++r) {
    const int nm = model.chains[r].n_massive, k = d.indep[r];
    std::array<L, N> G, MG;
    std::array<double, N> g, f;
    for (int j = 0; j < nm; ++j) {
      if (j == k) continue;  // the unit row e_r: moves below
      G[j] = row_of<W>(d.G_ap, d.passive_index(r, j));
      g[j] = d.Gd_p[d.passive_index(r, j)];
    }
    const Eigen::Matrix<double, N, N>& M = d.M[r];
    for (int i = 0; i < nm; ++i) {
      MG[i] = L(0.0);
      f[i] = d.C[r][i];
      for (int j = 0; j < nm; ++j) {
        if (j == k) continue;
        MG[i] += L(M(i, j)) * G[j];
        f[i] += M(i, j) * g[j];
      }
      if (k < nm) MG[i] = MG[i].with(r, MG[i][r] + M(i, k));
    }
    for (int i = 0; i < nm; ++i) {
      if (i == k) {
        I[r] += MG[i];
        Ca = Ca.with(r, Ca[r] + f[i]);
      } else {
        for (int a = 0; a < N; ++a) I[a] += L(G[i][a]) * MG[i];
        Ca += L(f[i]) * G[i];
      }
    }
  }
  for (int a = 0; a < N; ++a) {
    d.C_a[a] = Ca[a];
    for (int b = 0; b < N; ++b) d.I_aa(a, b) = I[a][b];
  }
}

template <int N, int W>
PackKernels<N> make_kernels(PackIsa isa, bool rows) {
  PackKernels<N> t{isa, sizeof(Model<N>), sizeof(Data<N, double>), &prepare<N, W>, &first_order<N, W>,
                   &second_order<N, W>, &dynamics<N, W>, nullptr, nullptr, nullptr};
  // the mechanism-level kernels hold a row of 6 in one vector of 8; the
  // 3 x 3 [G_u^a] is inverted by cofactors (small_inverse), cheaply enough
  if constexpr (N == 6) {
    if (rows) {
      t.first_order_mechanism = &first_order_mechanism<N, kRowLanes>;
      t.invert = &invert_by_rows<N, kRowLanes>;
      t.closed_chain = &closed_chain_rows<N, kRowLanes>;
    }
  }
  return t;
}

// What forward dynamics runs: the row kernels only where a row fits one
// register (AVX-512). In AVX2's two registers they are slower than the
// double code.
template <int N, int W>
const PackKernels<N>* kernels(PackIsa isa) {
  static const PackKernels<N> k = make_kernels<N, W>(isa, W >= kRowLanes);
  return &k;
}
// The same with the row kernels set on any instruction set, so that their
// arithmetic is tested on every CPU (tests/sim/test_chain_pack.cpp).
template <int N, int W>
const PackKernels<N>* kernels_with_rows(PackIsa isa) {
  static const PackKernels<N> k = make_kernels<N, W>(isa, true);
  return &k;
}

}  // namespace
}  // namespace loopsim
