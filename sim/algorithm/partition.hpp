// Choice of the independent coordinates phi_a (generalized coordinate
// partitioning, after Wehage and Haug).
//
// The paper takes the actuated joints as phi_a. That choice fails where the
// actuated mechanism has a direct-kinematic (type-2) singularity: [A] of HOCM
// turns singular and [G_a^p] grows without bound, although the linkage itself
// moves smoothly through it (shoulder-track and shoulder-coast cross such
// configurations: the three distal links become concurrent). Any other choice
// of one joint per chain whose [A] is regular describes the same motion, so
// the simulator may move phi_a there and back; the actuator efforts enter
// through independent_forces (virtual work), and the energy is unchanged.
//
// The score of a partition is max |[G_a^p]_ij| (dependent rate per unit
// independent rate, both in the units of scale.hpp: a slider's rate in
// lengths L per second, so the score is a pure number whatever the unit of
// length), computed by HOCM on the current chain Jacobians; the search is a
// coordinate descent over each chain's independent joint.
#pragma once

#include <algorithm>
#include <array>

#include "sim/algorithm/hocm.hpp"
#include "sim/model/scale.hpp"

namespace loopsim {

// max |[G_a^p]_ij| u_j / u_i of d.G_ap, u the joints' units (scale.hpp); NaN propagates.
template <int N>
double rate_map_size(const Model<N>& model, const Data<N>& d) {
  std::array<double, N> u_indep;
  for (int c = 0; c < N; ++c) u_indep[c] = joint_unit(model, c, d.indep[c]);
  const double inv_length = 1.0 / model.length;
  double worst = 0.0;
  for (int r = 0; r < N; ++r)
    for (int j = 0; j < N; ++j) {
      if (j == d.indep[r]) continue;
      const int i = d.passive_index(r, j);
      const double inv_u = model.chains[r].joints[j].type == JointType::Prismatic ? inv_length : 1.0;
      for (int c = 0; c < N; ++c) {
        const double g = std::abs(d.G_ap(i, c)) * u_indep[c] * inv_u;
        if (!(g <= worst)) worst = g;
      }
    }
  return worst;
}

// The score of the partition in d.indep (needs open_chain_positions). 1e300 when singular.
template <int N>
double partition_score(const Model<N>& model, Data<N>& d) {
  hocm_first_order(model, d);
  const double g = rate_map_size(model, d);
  return (g == g && d.rcond_mech > 0.0) ? g : 1e300;
}

// Best partition found from d.indep; leaves it in d.indep, returns its score.
// Steepest descent over single-chain changes: each round takes the best new
// independent joint of every chain and moves the chains whose gain ties the
// best (within 1e-9, together, so that symmetric chains move alike), so the
// result does not depend on the order of the chains.
template <int N>
double best_partition(const Model<N>& model, Data<N>& d) {
  double best = partition_score(model, d);
  for (int round = 0; round < 2 * N; ++round) {
    std::array<int, N> choice = d.indep;
    std::array<double, N> score;
    double round_best = best;
    for (int r = 0; r < N; ++r) {
      const int keep = d.indep[r];
      score[r] = best;
      for (int j = 0; j < N; ++j) {
        if (j == keep) continue;
        d.indep[r] = j;
        const double s = partition_score(model, d);
        if (s < score[r]) { score[r] = s; choice[r] = j; }
      }
      d.indep[r] = keep;
      round_best = std::min(round_best, score[r]);
    }
    if (!(round_best < best)) break;
    const std::array<int, N> before = d.indep;
    for (int r = 0; r < N; ++r)
      if (score[r] <= round_best * (1.0 + 1e-9)) d.indep[r] = choice[r];
    const double together = partition_score(model, d);
    if (together < best) { best = together; continue; }
    // the tied changes do not combine: the single best one (ties by chain index)
    d.indep = before;
    for (int r = 0; r < N; ++r)
      if (score[r] == round_best) { d.indep[r] = choice[r]; break; }
    best = round_best;
  }
  return best;
}

}  // namespace loopsim
