// Higher order loop constraint method, HOCM (paper section 3.2, eqs 21-33).
//
// Equating the platform velocity and acceleration of chain 1 (index 0) and of
// every other chain r gives the N_p x N_p system
//   [A] phi_p_dot  = [B] phi_a_dot        (eqs 27-28)
//   [A] phi_p_ddot = [B] phi_a_ddot + Q   (eqs 31-32), Q_r = H_r - H_1
// Block row r of [A] holds [1G_p^u] in block column 1 and -[rG_p^u] in block
// column r; of [B], -[1G_a^u] in column 1 and [rG_a^u] in column r. One LU
// factorization of [A] serves both orders (eqs 29, 33).
#pragma once

#include "sim/algorithm/rate_maps.hpp"

namespace loopsim {

// [A] and [B] of eq 27 from the chain Jacobians. Their zero pattern never
// changes: only the blocks are written.
template <int N, class S>
void hocm_assemble(Data<N, S>& d) {
  for (int r = 1; r < N; ++r) {
    const int row = (r - 1) * N;
    for (int j = 0; j < N; ++j) {
      if (j == d.indep[0]) d.B.col(0).template segment<N>(row) = -d.J[0].col(j);
      else d.A.col(d.passive_index(0, j)).template segment<N>(row) = d.J[0].col(j);
      if (j == d.indep[r]) d.B.col(r).template segment<N>(row) = d.J[r].col(j);
      else d.A.col(d.passive_index(r, j)).template segment<N>(row) = -d.J[r].col(j);
    }
  }
}

template <int N, class S>
void hocm_first_order(const Model<N>& model, Data<N, S>& d) {
  hocm_assemble(d);
  d.luA.compute(d.A);
  d.rcond_mech = d.luA.rcond();
  d.G_ap = d.B;
  d.luA.solve_in_place(d.G_ap);  // eq 29
  external_first_order(model, d);
}

template <int N, class S>
void hocm_second_order(const Model<N>& model, Data<N, S>& d) {
  for (int r = 1; r < N; ++r) d.Gd_p.template segment<N>((r - 1) * N) = d.H[r] - d.H[0];  // Q
  d.luA.solve_in_place(d.Gd_p);  // eq 33
  external_second_order(model, d);
}

}  // namespace loopsim
