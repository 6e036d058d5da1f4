// Assembly aids of the general path: moving every joint of a graph
// mechanism (graph_mechanism.hpp) towards cut-like targets by damped least
// squares (Levenberg-Marquardt on the residual of graph_constraints), e.g.
// each chain of a chain-format file towards the platform's home pose before
// the loops are closed (graph_close_loops holds the independent joints).
// Chains that cannot reach a target exactly (fewer joints than the task's
// dimension) end at their least-squares pose.
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "sim/algorithm/graph_constraints.hpp"
#include "sim/model/graph_data.hpp"

namespace loopsim {

struct GraphReachResult {
  int iterations = 0;
  double residual = 0.0;  // largest |row| at the end
};

// q moved to (a local) minimum of |Phi_targets(q)|^2, small steps first.
inline GraphReachResult graph_reach_targets(const GraphMechanism& g, const std::vector<GraphCut>& targets,
                                            Eigen::VectorXd& q, int max_iterations = 100) {
  GraphMechanism t = g;
  t.cuts = targets;
  GraphData d = make_graph_data(t);
  GraphReachResult r;
  if (targets.empty()) return r;
  double lambda = 1e-3;
  auto cost = [&](const Eigen::VectorXd& x) {
    graph_positions(t, d, x);
    graph_constraints(t, d, false);
    return d.phi.squaredNorm();
  };
  double c = cost(q);
  for (; r.iterations < max_iterations && c > 1e-30; ++r.iterations) {
    const Eigen::MatrixXd A = d.A;
    const Eigen::VectorXd phi = d.phi;
    Eigen::MatrixXd H = A.transpose() * A;
    const Eigen::VectorXd grad = A.transpose() * phi;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd Hd = H;
      Hd.diagonal().array() += lambda * (1.0 + H.diagonal().array());
      const Eigen::VectorXd step = Hd.ldlt().solve(-grad);
      const Eigen::VectorXd trial = q + step;
      const double ct = cost(trial);
      if (ct < c) {
        q = trial;
        c = ct;
        lambda = std::max(lambda * 0.3, 1e-12);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;  // at a least-squares point (d holds A at the accepted q otherwise)
  }
  graph_positions(t, d, q);
  graph_constraints(t, d, false);
  r.residual = d.m ? d.phi.cwiseAbs().maxCoeff() : 0.0;
  return r;
}

}  // namespace loopsim
