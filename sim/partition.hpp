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
// independent rate), computed by HOCM on the current chain Jacobians; the
// search is a coordinate descent over each chain's independent joint.
#pragma once

#include "sim/hocm.hpp"

namespace loopsim {

// max |G_a^p| of the partition in d.indep (needs open_chain_positions). Infinite when singular.
template <int N>
double partition_score(const Model<N>& model, Data<N>& d) {
  hocm_first_order(model, d);
  const double g = d.G_ap.cwiseAbs().maxCoeff();
  return (g == g && d.rcond_mech > 0.0) ? g : 1e300;
}

// Best partition found from d.indep; leaves it in d.indep, returns its score.
template <int N>
double best_partition(const Model<N>& model, Data<N>& d) {
  double best = partition_score(model, d);
  for (int sweep = 0; sweep < 2; ++sweep) {
    bool improved = false;
    for (int r = 0; r < N; ++r) {
      const int keep = d.indep[r];
      int choice = keep;
      for (int j = 0; j < N; ++j) {
        if (j == keep) continue;
        d.indep[r] = j;
        const double s = partition_score(model, d);
        if (s < best) { best = s; choice = j; improved = true; }
      }
      d.indep[r] = choice;
    }
    if (!improved) break;
  }
  return best;
}

}  // namespace loopsim
