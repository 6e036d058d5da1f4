// Per-chain pieces of [G_a^phi] and ([Gdot_a^phi] phi_a_dot) (eqs 47-51) and
// the external kinematics through chain 1 (eqs 52-55; chain index 0 here).
#pragma once

#include "sim/model/data.hpp"

namespace loopsim {

// [rG_a] (eq 47): row k_r selects the chain's own actuated rate, the other rows
// are the chain's rows of [G_a^p].
template <int N, class S>
void chain_rate_map(const Model<N>& /*model*/, const Data<N, S>& d, int r, Eigen::Matrix<S, N, N>& Gr) {
  const int k = d.indep[r];
  for (int j = 0; j < N; ++j) {
    if (j == k) {
      Gr.row(j).setZero();
      Gr(j, r) = S(1.0);
    } else {
      Gr.row(j) = d.G_ap.row(d.passive_index(r, j));
    }
  }
}

// ([rGdot_a] phi_a_dot) (eq 49): zero on the actuated joint.
template <int N, class S>
void chain_rate_bias(const Model<N>& /*model*/, const Data<N, S>& d, int r, Eigen::Matrix<S, N, 1>& g) {
  const int k = d.indep[r];
  for (int j = 0; j < N; ++j) g[j] = j == k ? S(0.0) : d.Gd_p[d.passive_index(r, j)];
}

// [G_a^u] = [1G_phi^u][1G_a] (eq 53).
template <int N, class S>
void external_first_order(const Model<N>& model, Data<N, S>& d) {
  Eigen::Matrix<S, N, N> G0;
  chain_rate_map(model, d, 0, G0);
  d.G_au.noalias() = d.J[0] * G0;
}

// H_a = [1G_phi^u]([1Gdot_a] phi_a_dot) + H(1phi, 1phi_dot) (eq 55).
template <int N, class S>
void external_second_order(const Model<N>& model, Data<N, S>& d) {
  Eigen::Matrix<S, N, 1> g0;
  chain_rate_bias(model, d, 0, g0);
  d.H_a.noalias() = d.J[0] * g0;
  d.H_a += d.H[0];
}

}  // namespace loopsim
