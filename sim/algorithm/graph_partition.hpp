// Rank, partition and rate maps of a graph mechanism's loop constraints
// (graph_constraints.hpp), the general form of the paper's PCDM/HOCM steps:
//   - the rank r of A at a pose by pivoted QR of A^T, the independent rows
//     kept and the redundant ones dropped; the degrees of freedom n - r;
//   - a partition of q into independent coordinates a (the actuated joints
//     first, then others while the DOF exceed them; with redundant actuation
//     DOF of the actuated ones) and dependent p with A_p square and
//     invertible (pivoted QR on the passive columns, then the actuated);
//   - qdot = G qdot_a, qddot = G qddot_a + g with A_p G_p = -A_a and
//     A_p g_p = -b (eqs 48-50 in spirit);
//   - a Newton projection of the dependent coordinates onto Phi = 0.
// Thresholds are relative (GraphSettings::rank_tolerance).
#pragma once

#include <algorithm>
#include <string>

#include "sim/algorithm/graph_constraints.hpp"
#include "sim/model/error.hpp"

namespace loopsim {

// d.rank, d.rows, d.redundant_rows and d.dof from A (graph_constraints).
inline void graph_constraint_rank(GraphData& d) {
  d.rows.clear();
  d.redundant_rows.clear();
  if (d.m == 0) {
    d.rank = 0;
  } else {
    d.qr.setThreshold(d.settings.rank_tolerance);
    d.qr.compute(d.A.transpose());
    d.rank = static_cast<int>(d.qr.rank());
    const auto& perm = d.qr.colsPermutation().indices();
    for (int k = 0; k < d.m; ++k) (k < d.rank ? d.rows : d.redundant_rows).push_back(perm[k]);
    std::sort(d.rows.begin(), d.rows.end());
    std::sort(d.redundant_rows.begin(), d.redundant_rows.end());
  }
  d.dof = d.n - d.rank;
}

// out = the independent rows of A restricted to the columns `cols`.
inline void graph_rows_cols(const GraphData& d, const std::vector<int>& cols, Eigen::MatrixXd& out) {
  out.resize(d.rows.size(), cols.size());
  for (size_t i = 0; i < d.rows.size(); ++i)
    for (size_t k = 0; k < cols.size(); ++k) out(i, k) = d.A(d.rows[i], cols[k]);
}

// out = the independent rows of v.
inline void graph_rows_of(const GraphData& d, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out.resize(d.rows.size());
  for (size_t i = 0; i < d.rows.size(); ++i) out[i] = v[d.rows[i]];
}

// Chooses d.indep and d.dep at the current pose (needs graph_constraint_rank):
// the dependent coordinates are passive joints where the passive columns of A
// reach its rank (pivoted QR), so the actuated joints are all independent.
// With more actuated joints than degrees of freedom (redundant actuation,
// section 4.2) the passive columns cannot reach the rank: every passive joint
// whose column adds to it is dependent, and the rest of the rank is made up
// from the actuated columns that are best conditioned against those (pivoted
// QR of their part outside the passive columns' span); the other actuated
// joints come first among the independent ones. Throws SimulationError where
// the actuated joints are at most the DOF but cannot all be independent (a
// singular pose for them), or the columns cannot reach the rank.
inline void graph_partition(const GraphMechanism& g, GraphData& d) {
  std::vector<int> actuated, passive;
  for (int j = 0; j < d.n; ++j) (g.joints[j].actuated ? actuated : passive).push_back(j);
  const std::string who = "graph mechanism '" + g.name + "': the " + std::to_string(actuated.size()) +
                          " actuated joints ";
  graph_rows_cols(d, passive, d.A_p);
  d.qr.setThreshold(d.settings.rank_tolerance);
  if (!passive.empty()) d.qr.compute(d.A_p);
  const int passive_rank = passive.empty() ? 0 : static_cast<int>(d.qr.rank());
  std::vector<bool> is_dep(d.n, false);
  for (int k = 0; k < passive_rank; ++k) is_dep[passive[d.qr.colsPermutation().indices()[k]]] = true;
  const bool redundant = static_cast<int>(actuated.size()) > d.dof;
  if (passive_rank < d.rank && !redundant)
    throw SimulationError(who + "cannot all be independent (" + std::to_string(d.dof) + " DOF here)");
  if (passive_rank < d.rank) {
    // The actuated columns' part outside the span of the passive ones: Q^T A_act below the passive rank.
    graph_rows_cols(d, actuated, d.A_a);
    const Eigen::MatrixXd outside =
        passive.empty() ? d.A_a
                        : Eigen::MatrixXd((d.qr.householderQ().transpose() * d.A_a).bottomRows(d.rank - passive_rank));
    d.qr.compute(outside);
    if (static_cast<int>(d.qr.rank()) < d.rank - passive_rank)
      throw SimulationError(who + "and the passive ones do not reach the closure's rank " + std::to_string(d.rank) +
                            " here");
    for (int k = 0; k < d.rank - passive_rank; ++k) is_dep[actuated[d.qr.colsPermutation().indices()[k]]] = true;
  }
  d.indep.clear();
  d.dep.clear();
  for (int j : actuated) (is_dep[j] ? d.dep : d.indep).push_back(j);
  for (int j : passive) (is_dep[j] ? d.dep : d.indep).push_back(j);
  std::sort(d.dep.begin(), d.dep.end());
  d.partitioned = true;
}

// G (n x dof) from A at the current partition: G_a = 1, G_p = -A_p^-1 A_a.
// Returns false where A_p is singular (rcond below settings.rcond_min).
inline bool graph_rate_map(GraphData& d) {
  graph_rows_cols(d, d.dep, d.A_p);
  d.lu_p.compute(d.A_p);
  d.rcond_p = d.dep.empty() ? 1.0 : d.lu_p.rcond();
  const int dof = static_cast<int>(d.indep.size());
  d.G.setZero(d.n, dof);
  for (int i = 0; i < dof; ++i) d.G(d.indep[i], i) = 1.0;
  if (d.dep.empty()) return true;
  graph_rows_cols(d, d.indep, d.A_a);
  d.G_p.noalias() = d.lu_p.solve(d.A_a);
  for (size_t k = 0; k < d.dep.size(); ++k) d.G.row(d.dep[k]) = -d.G_p.row(k);
  return d.rcond_p >= d.settings.rcond_min;
}

// g (n) from b: g_a = 0, A_p g_p = -b (needs graph_rate_map's factorisation).
inline void graph_acceleration_bias(GraphData& d) {
  d.g.setZero(d.n);
  if (d.dep.empty()) return;
  graph_rows_of(d, d.b, d.rows_rhs);
  d.rows_rhs = d.lu_p.solve(d.rows_rhs).eval();
  for (size_t k = 0; k < d.dep.size(); ++k) d.g[d.dep[k]] = -d.rows_rhs[k];
}

struct GraphClosureResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // largest |Phi| row at the end
};

// Newton on the dependent coordinates, the independent ones held, until every
// row of Phi is below tol: A_p dq_p = -Phi on the independent rows. Leaves the
// poses and A of the result in d (graph_positions, graph_constraints).
inline GraphClosureResult graph_close_loops(const GraphMechanism& g, GraphData& d, Eigen::VectorXd& q,
                                            double tol = 1e-13, int max_iterations = 30) {
  GraphClosureResult r;
  for (;; ++r.iterations) {
    graph_positions(g, d, q);
    graph_constraints(g, d, false);
    r.residual = d.m ? d.phi.cwiseAbs().maxCoeff() : 0.0;
    if (r.residual <= tol) {
      r.converged = true;
      return r;
    }
    if (r.iterations == max_iterations || !q.allFinite()) return r;
    graph_rows_of(d, d.phi, d.rows_rhs);
    graph_rows_cols(d, d.dep, d.A_p);
    d.lu_p.compute(d.A_p);
    d.rows_rhs = d.lu_p.solve(d.rows_rhs).eval();
    for (size_t k = 0; k < d.dep.size(); ++k) q[d.dep[k]] -= d.rows_rhs[k];
  }
}

}  // namespace loopsim
