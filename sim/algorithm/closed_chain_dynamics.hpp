// Closed-chain dynamics by virtual work (paper section 2.2, eqs 9-14):
//   T_a = [I_aa] phi_a_ddot + C_a
//   [I_aa] = sum_r [rG_a]^T [rI*] [rG_a] + [G_a^u]^T M_u [G_a^u]          (eq 13)
//   C_a    = sum_r [rG_a]^T ([rI*]([rGdot_a] phi_a_dot) + rC)
//            + [G_a^u]^T (M_u H_a + C_u)                                  (eq 14)
// The last terms project the platform, modelled in u (chain_dynamics.hpp).
#pragma once

#include "sim/algorithm/rate_maps.hpp"

namespace loopsim {

namespace detail {
// Adds chain r's terms of eqs 13-14, using only its first NM joints: the rows
// and columns of [rI*] past the last massive link are zero. Row j of [rG_a]
// is the row of [G_a^p] of a passive joint and the unit row e_r for the
// independent one, whose products are taken as moves, not multiplications:
//   [rI*][rG_a] row i = sum_{j passive} rI*_ij g_j + rI*_ik e_r
//   [I_aa] += sum_{i passive} g_i^T ([rI*][rG_a])_i + e_r^T ([rI*][rG_a])_k
template <int N, int NM>
void add_chain_terms(const Model<N>& model, Data<N, double>& d, int r) {
  using Rows = Eigen::Matrix<double, NM, N, Eigen::RowMajor>;
  Rows G, MG;
  Eigen::Matrix<double, NM, 1> g;
  const int k = d.indep[r];
  for (int j = 0; j < NM; ++j) {
    if (j == k) {  // not read
      G.row(j).setZero();
      g[j] = 0.0;
      continue;
    }
    G.row(j) = d.G_ap.row(d.passive_index(r, j));
    g[j] = d.Gd_p[d.passive_index(r, j)];
  }
  (void)model;
  const Eigen::Matrix<double, NM, NM> M = d.M[r].template topLeftCorner<NM, NM>();
  Eigen::Matrix<double, NM, 1> f = d.C[r].template head<NM>();
  for (int i = 0; i < NM; ++i) {
    MG.row(i).setZero();
    for (int j = 0; j < NM; ++j) {
      if (j == k) continue;
      MG.row(i) += M(i, j) * G.row(j);
      f[i] += M(i, j) * g[j];
    }
    if (k < NM) MG(i, r) += M(i, k);
  }
  for (int i = 0; i < NM; ++i) {
    if (i == k) {
      d.I_aa.row(r) += MG.row(i);
      d.C_a[r] += f[i];
    } else {
      d.I_aa.noalias() += G.row(i).transpose() * MG.row(i);
      d.C_a += f[i] * G.row(i).transpose();
    }
  }
}

template <int N, int NM = 1>
void add_chain_terms(const Model<N>& model, Data<N, double>& d, int r, int n_massive) {
  if constexpr (NM <= N) {
    if (n_massive == NM) add_chain_terms<N, NM>(model, d, r);
    else add_chain_terms<N, NM + 1>(model, d, r, n_massive);
  }
}
}  // namespace detail

// The platform's terms of eqs 13-14, with which [I_aa] and C_a start.
template <int N>
void closed_chain_platform_terms(Data<N, double>& d) {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  const MatN MG = d.M_u * d.G_au;
  d.I_aa.noalias() = d.G_au.transpose() * MG;
  VecN f = d.C_u;
  f.noalias() += d.M_u * d.H_a;
  d.C_a.noalias() = d.G_au.transpose() * f;
}

template <int N>
void closed_chain_dynamics(const Model<N>& model, Data<N, double>& d) {
  closed_chain_platform_terms(d);
  for (int r = 0; r < N; ++r) detail::add_chain_terms(model, d, r, model.chains[r].n_massive);
}

}  // namespace loopsim
