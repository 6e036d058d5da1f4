// Closed-chain dynamics by virtual work (paper section 2.2, eqs 9-14):
//   T_a = [I_aa] phi_a_ddot + C_a
//   [I_aa] = sum_r [rG_a]^T [rI*] [rG_a] + [G_a^u]^T M_u [G_a^u]          (eq 13)
//   C_a    = sum_r [rG_a]^T ([rI*]([rGdot_a] phi_a_dot) + rC)
//            + [G_a^u]^T (M_u H_a + C_u)                                  (eq 14)
// The last terms project the platform, modelled in u (chain_dynamics.hpp).
#pragma once

#include "sim/rate_maps.hpp"

namespace loopsim {

template <int N>
void closed_chain_dynamics(const Model<N>& model, Data<N, double>& d) {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  const MatN MG = d.M_u * d.G_au;
  d.I_aa.noalias() = d.G_au.transpose() * MG;
  VecN f = d.C_u;
  f.noalias() += d.M_u * d.H_a;
  d.C_a.noalias() = d.G_au.transpose() * f;
  MatN Gr;
  VecN gr;
  for (int r = 0; r < N; ++r) {
    chain_rate_map(model, d, r, Gr);
    chain_rate_bias(model, d, r, gr);
    const MatN MGr = d.M[r] * Gr;
    d.I_aa.noalias() += Gr.transpose() * MGr;
    VecN fr = d.C[r];
    fr.noalias() += d.M[r] * gr;
    d.C_a.noalias() += Gr.transpose() * fr;
  }
}

}  // namespace loopsim
