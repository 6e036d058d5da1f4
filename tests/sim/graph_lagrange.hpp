// The reference dynamics of a graph mechanism in all its tree coordinates, by
// Lagrange multipliers on the independent constraint rows:
//   [M A^T; A 0] [qdd; lambda] = [tau - C; -b],
// from the tree terms and the closure that graph_forward_dynamics leaves in
// the workspace (d.M, d.C with gravity, d.A, d.b, d.rows). It shares none of
// the projection (G, g, I_aa, C_a) that it checks.
#pragma once

#include <Eigen/LU>

#include "sim/model/graph_data.hpp"

namespace loopsim::test {

inline Eigen::VectorXd lagrange_accelerations(const GraphData& d, const Eigen::VectorXd& tau) {
  const int n = d.n, r = static_cast<int>(d.rows.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + r, n + r);
  Eigen::VectorXd rhs(n + r);
  K.topLeftCorner(n, n) = d.M;
  rhs.head(n) = tau - d.C;
  for (int i = 0; i < r; ++i) {
    K.block(n + i, 0, 1, n) = d.A.row(d.rows[i]);
    K.block(0, n + i, n, 1) = d.A.row(d.rows[i]).transpose();
    rhs[n + i] = -d.b[d.rows[i]];
  }
  return K.fullPivLu().solve(rhs).head(n);
}

}  // namespace loopsim::test
