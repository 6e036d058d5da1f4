// Effort distribution for redundant actuation on the general path (paper
// section 4.2, eqs 56-59): with more actuated joints s than degrees of
// freedom, the generalized forces T_a on the independent coordinates are
// produced by every T_s with
//   [G_a^s]^T T_s = T_a                                              (eq 57)
// ([G_a^s]: the rows of G of the joints in s). The one closest to the desired
// efforts (T_s)_n = (T_min + T_max) / 2 in the weighting W (diagonal) is
//   T_s = (T_s)_n + W^-1 [G_a^s] ([G_a^s]^T W^-1 [G_a^s])^-1 (T_a - [G_a^s]^T (T_s)_n)
// (eqs 58-59, one product fewer). The fast path's counterpart is
// torque_distribution.hpp.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "sim/model/graph_data.hpp"

namespace loopsim {

// The driven joints and their actuators, fixed per scene.
struct GraphActuation {
  std::vector<int> joints;  // tree joint indices, the actuated ones
  Eigen::VectorXd weight;   // diagonal of W, > 0: larger loads that actuator less
  Eigen::VectorXd desired;  // (T_s)_n
};

// Scratch of graph_distribute_efforts, sized on first use.
struct GraphDistributionWork {
  Eigen::MatrixXd G_s, WiG, S;
  Eigen::VectorXd lambda;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

// T_s of eqs 58-59 for T_a at the state whose G d holds (graph_rate_map).
// Returns the reciprocal condition of [G_a^s]^T W^-1 [G_a^s]; 0, T_s
// untouched, where the driven joints cannot produce every T_a there.
inline double graph_distribute_efforts(const GraphData& d, const GraphActuation& act, const Eigen::VectorXd& T_a,
                                       Eigen::VectorXd& T_s, GraphDistributionWork& w) {
  const int ns = static_cast<int>(act.joints.size()), f = static_cast<int>(d.G.cols());
  w.G_s.resize(ns, f);
  w.WiG.resize(ns, f);
  for (int i = 0; i < ns; ++i) {
    w.G_s.row(i) = d.G.row(act.joints[i]);
    w.WiG.row(i) = w.G_s.row(i) / act.weight[i];
  }
  w.S.noalias() = w.G_s.transpose() * w.WiG;
  if (f == 0) {
    T_s = act.desired;
    return 1.0;
  }
  w.lu.compute(w.S);
  const double rcond = w.lu.rcond();
  if (!(rcond > 1e-14)) return 0.0;
  w.lambda = T_a;
  w.lambda.noalias() -= w.G_s.transpose() * act.desired;
  w.lambda = w.lu.solve(w.lambda).eval();
  T_s = act.desired;
  T_s.noalias() += w.WiG * w.lambda;
  return rcond;
}

}  // namespace loopsim
