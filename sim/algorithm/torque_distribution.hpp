// Torque distribution for redundant actuation (paper section 4.2, eqs 56-59).
//
// When more joints s are driven than the mechanism has freedoms, inverse
// dynamics still gives the generalized forces T_a on the N_a independent
// coordinates (eqs 9-10). By virtual work (eq 56) the joint efforts T_s of the
// driven set produce them when
//   [G_a^s]^T T_s = T_a                                                (eq 57)
// with [G_a^s] the rows of [G_a^phi] (eq 48) of the joints in s. Of all such
// T_s the one closest to the desired efforts (T_s)_n = (T_min + T_max) / 2 in
// the actuator-capacity weighting W (diagonal here) is
//   T_s = P T_a + (I - P [G_a^s]^T) (T_s)_n,
//   P   = W^-1 [G_a^s] ([G_a^s]^T W^-1 [G_a^s])^-1                   (eqs 58-59)
// Sizes are bounded by N_phi, so nothing is allocated per call.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/model/error.hpp"
#include "sim/algorithm/forward_dynamics.hpp"
#include "sim/math/small_lu.hpp"

namespace loopsim {

template <int N>
using DrivenVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Dims<N>::NPHI, 1>;

// The driven set s and its actuators: immutable, set up once.
template <int N>
struct RedundantActuation {
  std::vector<int> joints;  // phi indices (chain-major, Model::phi_index), N_a <= N_s <= N_phi, distinct
  DrivenVector<N> weight;   // diagonal of W, > 0 (larger: a weaker actuator, loaded less)
  DrivenVector<N> desired;  // (T_s)_n = (T_min + T_max) / 2
};

// Throws InputError naming `what` when the set is malformed.
template <int N>
void check_redundant_actuation(const RedundantActuation<N>& ra, const std::string& what) {
  const int ns = static_cast<int>(ra.joints.size());
  if (ns < N || ns > Dims<N>::NPHI)
    throw InputError(what + ": " + std::to_string(ns) + " driven joints; needs " + std::to_string(N) + " to " +
                     std::to_string(Dims<N>::NPHI));
  for (int i = 0; i < ns; ++i) {
    if (ra.joints[i] < 0 || ra.joints[i] >= Dims<N>::NPHI)
      throw InputError(what + ": joint index " + std::to_string(ra.joints[i]) + " out of range");
    if (std::count(ra.joints.begin(), ra.joints.end(), ra.joints[i]) > 1)
      throw InputError(what + ": joint " + std::to_string(ra.joints[i]) + " appears twice");
  }
  if (ra.weight.size() != ns || ra.desired.size() != ns)
    throw InputError(what + ": one weight and one desired effort per driven joint");
  for (int i = 0; i < ns; ++i)
    if (!(ra.weight[i] > 0.0) || !std::isfinite(ra.weight[i]) || !std::isfinite(ra.desired[i]))
      throw InputError(what + ": weights must be positive and finite, desired efforts finite");
}

// Row of [G_a^phi] (eq 48) for joint k: a unit row for an independent joint,
// its row of [G_a^p] for a dependent one. Needs d.G_ap at the current state.
template <int N>
Eigen::Matrix<double, 1, N> rate_map_row(const Data<N>& d, int k) {
  const int r = k / N, j = k % N;
  if (j == d.indep[r]) return Eigen::Matrix<double, 1, N>::Unit(r);
  return d.G_ap.row(d.passive_index(r, j));
}

// T_s of eqs 58-59 for the generalized forces T_a, at the state whose loop
// constraints d holds. Returns the reciprocal condition of
// [G_a^s]^T W^-1 [G_a^s]; 0 (and T_s untouched) when the driven set cannot
// produce every T_a there (its rows of [G_a^phi] do not span R^N_a).
template <int N>
double distribute_torques(const Data<N>& d, const RedundantActuation<N>& ra, const JointVector<N>& T_a,
                          DrivenVector<N>& T_s) {
  const int ns = static_cast<int>(ra.joints.size());
  Eigen::Matrix<double, Eigen::Dynamic, N, 0, Dims<N>::NPHI, N> G(ns, N), WiG(ns, N);
  for (int i = 0; i < ns; ++i) {
    G.row(i) = rate_map_row(d, ra.joints[i]);
    WiG.row(i) = G.row(i) / ra.weight[i];
  }
  const Eigen::Matrix<double, N, N> S = G.transpose() * WiG;  // [G_a^s]^T W^-1 [G_a^s]
  Eigen::Matrix<double, N, N> S_inv;
  const double rcond = SmallLU<double, N>::invert(S, S_inv);
  if (!(rcond > 1e-14)) return 0.0;
  // T_s = (T_s)_n + P (T_a - [G_a^s]^T (T_s)_n): the same as eq 59, one product fewer
  const JointVector<N> lambda = S_inv * (T_a - G.transpose() * ra.desired);
  T_s = ra.desired + WiG * lambda;
  return rcond;
}

}  // namespace loopsim
