// Intermediate coordinate transfer method, ICTM (paper section 3.3, eqs 34-51).
//
// Each chain is inverted on its own, r_phi_dot = [rG_u^phi] u_dot with
// [rG_u^phi] = [rG_phi^u]^-1 (eq 34; by 3 x 3 blocks for a chain that ends in
// a spherical joint, chain_inverse.hpp) and rV = -[rG_u^phi] H_r (eq 36). Their
// actuated rows stack into [G_u^a], the passive rows into [G_u^p] (eq 37), and
//   [G_a^u] = [G_u^a]^-1,  H_a = -[G_a^u] V_a          (eq 41)
//   [G_a^p] = [G_u^p][G_a^u]                             (eq 45)
//   ([Gdot_a^p] phi_a_dot) = V_p - [G_a^p] V_a          (eq 46)
//
// A chain whose own Jacobian is singular (a planar elbow at full extension)
// makes the per-chain inversion meaningless although the mechanism is fine:
// the paper's "algorithmic singularity" (section 5). When the worst chain's
// reciprocal condition number falls below ictm_rcond_min, this evaluation is
// done by HOCM instead and counted in Data::fallbacks.
#pragma once

#include "sim/algorithm/chain_inverse.hpp"
#include "sim/algorithm/hocm.hpp"

namespace loopsim {

// From the stacked rows [G_u^a], [G_u^p] (eq 37): [G_a^u] and [G_a^p].
template <int N, class S>
void ictm_first_order_mechanism(Data<N, S>& d) {
  d.rcond_mech = small_inverse<S, N>(d.G_ua, d.G_au);  // eq 41
  d.G_ap.noalias() = d.G_up.lazyProduct(d.G_au);   // eq 45
}

// From the stacked V_a, V_p (eq 38): ([Gdot_a^p] phi_a_dot) and H_a.
template <int N, class S>
void ictm_second_order_mechanism(Data<N, S>& d) {
  d.Gd_p = d.V_p;
  d.Gd_p.noalias() -= d.G_ap.lazyProduct(d.V_a);   // eq 46
  d.H_a.noalias() = -(d.G_au * d.V_a);  // eq 41
}

template <int N, class S>
void ictm_first_order(const Model<N>& model, Data<N, S>& d, double ictm_rcond_min) {
  d.fell_back = false;
  d.rcond_chain_min = 1.0;
  for (int r = 0; r < N; ++r) {
    const double rc = chain_jacobian_inverse(model.chains[r], d.frames[r], d.J[r], d.Jinv[r]);  // eq 34
    if (rc < d.rcond_chain_min) d.rcond_chain_min = rc;
    if (!(rc >= ictm_rcond_min)) {  // also catches NaN
      d.fell_back = true;
      ++d.fallbacks;
      hocm_first_order(model, d);
      return;
    }
    const int k = d.indep[r];
    for (int j = 0; j < N; ++j) {
      if (j == k) d.G_ua.row(r) = d.Jinv[r].row(j);
      else d.G_up.row(d.passive_index(r, j)) = d.Jinv[r].row(j);
    }
  }
  ictm_first_order_mechanism(d);
}

template <int N, class S>
void ictm_second_order(const Model<N>& model, Data<N, S>& d) {
  if (d.fell_back) {
    hocm_second_order(model, d);
    return;
  }
  for (int r = 0; r < N; ++r) {
    const Eigen::Matrix<S, N, 1> V = -(d.Jinv[r] * d.H[r]);  // eq 36
    const int k = d.indep[r];
    for (int j = 0; j < N; ++j) {
      if (j == k) d.V_a[r] = V[j];
      else d.V_p[d.passive_index(r, j)] = V[j];
    }
  }
  ictm_second_order_mechanism(d);
}

}  // namespace loopsim
