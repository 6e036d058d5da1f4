// The mechanism's own length, and the weights that make its joint
// coordinates, closure residuals and rate maps free of the unit of length.
//
// Every threshold of the simulator is a pure number applied to such a
// dimensionless quantity, so that rotating, translating or mirroring a
// mechanism, reordering its chains or changing its unit of length changes
// nothing but round-off: a prismatic coordinate counts in units of L, a
// revolute one in radians; a position residual in units of L, an orientation
// residual in radians.
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/model/model.hpp"

namespace loopsim {

// L: the largest of the spread of the chains' base anchors, the spread of
// their platform attachment points and the longest chain's offsets from its
// first joint to the platform (the base anchors' absolute positions do not
// enter: L does not move with the mechanism). 1 for a mechanism without any
// length (then nothing has a unit of length to be free of).
template <int N>
double mechanism_length(const Model<N>& m) {
  double L = 0.0;
  for (int r = 0; r < N; ++r) {
    const ChainModel<N>& c = m.chains[r];
    double reach = c.t_end.norm();
    for (int j = 1; j < N; ++j) reach += c.joints[j].t0.norm();
    L = std::max(L, reach);
    for (int s = 0; s < r; ++s) {
      L = std::max(L, (c.joints[0].t0 - m.chains[s].joints[0].t0).norm());
      L = std::max(L, (c.attach_P - m.chains[s].attach_P).norm());
    }
  }
  return L > 0.0 && std::isfinite(L) ? L : 1.0;
}

// The unit of joint j of chain r: L for a prismatic joint, 1 for a revolute one.
template <int N>
double joint_unit(const Model<N>& m, int r, int j) {
  return m.chains[r].joints[j].type == JointType::Prismatic ? m.length : 1.0;
}

// The unit of row i of a closure residual (closure_residual: the task rows of
// (position, orientation)): L for a position row, 1 for an orientation row.
template <int N>
double residual_unit(const Model<N>& m, int i) {
  return Model<N>::task_rows()[i] < 3 ? m.length : 1.0;
}

// max |r_i| / unit_i over a closure residual.
template <int N>
double residual_size(const Model<N>& m, const Eigen::Matrix<double, N, 1>& e) {
  double worst = 0.0;
  for (int i = 0; i < N; ++i) {
    const double a = std::abs(e[i]) / residual_unit(m, i);
    if (!(a <= worst)) worst = a;  // NaN propagates
  }
  return worst;
}

}  // namespace loopsim
