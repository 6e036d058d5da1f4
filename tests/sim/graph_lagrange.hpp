// The reference dynamics of a graph mechanism in all its tree coordinates, by
// Lagrange multipliers on the independent constraint rows:
//   [M A^T; A 0] [qdd; lambda] = [tau - C; -b],
// from the tree terms and the closure that graph_forward_dynamics leaves in
// the workspace (d.M, d.C with gravity, d.A, d.b, d.rows). It shares none of
// the projection (G, g, I_aa, C_a) that it checks. LagrangeReference
// integrates those equations in all coordinates, as an independent
// reference trajectory for the general path's stepping.
#pragma once

#include <Eigen/Dense>

#include "sim/algorithm/graph_dynamics.hpp"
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

// The reference: q and qd in all joint coordinates, qdd from
// [M A^T; A 0] [qdd; lambda] = [-C; -b] (no efforts), classical RK4, and
// after each step q and qd projected onto Phi = 0, A qd = 0 by least-norm
// Gauss-Newton corrections (all coordinates moved, not a partition's
// dependent ones).
struct LagrangeReference {
  GraphMechanism g;
  GraphData d;
  Eigen::Vector3d gravity;
  Eigen::VectorXd q, qd;

  Eigen::VectorXd accelerations(const Eigen::VectorXd& q_, const Eigen::VectorXd& qd_) {
    graph_positions(g, d, q_);
    graph_velocities(g, d, qd_);
    graph_constraints(g, d, true);
    graph_mass_matrix(g, d);
    graph_bias_forces(g, d, gravity);
    const int n = d.n, m = d.m;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = d.M;
    K.topRightCorner(n, m) = d.A.transpose();
    K.bottomLeftCorner(m, n) = d.A;
    Eigen::VectorXd rhs(n + m);
    rhs << -d.C, -d.b;
    // redundant rows make K singular: the least-squares solution of a consistent system
    return K.completeOrthogonalDecomposition().solve(rhs).head(n);
  }
  void step(double h) {
    Eigen::VectorXd kq[4], kv[4];
    const double c[4] = {0.0, 0.5, 0.5, 1.0};
    for (int s = 0; s < 4; ++s) {
      const Eigen::VectorXd qs = s ? Eigen::VectorXd(q + c[s] * h * kq[s - 1]) : q;
      const Eigen::VectorXd vs = s ? Eigen::VectorXd(qd + c[s] * h * kv[s - 1]) : qd;
      kq[s] = vs;
      kv[s] = accelerations(qs, vs);
    }
    q += h / 6 * (kq[0] + 2 * kq[1] + 2 * kq[2] + kq[3]);
    qd += h / 6 * (kv[0] + 2 * kv[1] + 2 * kv[2] + kv[3]);
    for (int it = 0; it < 10; ++it) {
      graph_positions(g, d, q);
      graph_constraints(g, d, false);
      if (d.phi.cwiseAbs().maxCoeff() < 1e-14) break;
      q -= d.A.completeOrthogonalDecomposition().solve(d.phi);
    }
    graph_positions(g, d, q);
    graph_constraints(g, d, false);
    qd -= d.A.completeOrthogonalDecomposition().solve(d.A * qd);
  }
};

}  // namespace loopsim::test
