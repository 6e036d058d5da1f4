// Dynamics of a general closed-chain mechanism (graph_mechanism.hpp) in
// minimal coordinates, the paper's virtual-work projection (eqs 9-14) on a
// spanning tree:
//   tree:       M(q) qdd + C(q, qd) = tau     (M by the composite rigid body
//               algorithm, C with gravity by recursive Newton-Euler at qdd = 0)
//   constraint: qd = G qd_a, qdd = G qdd_a + g  (graph_partition.hpp)
//   projected:  I_aa = G^T M G, C_a = G^T (M g + C), T_a = G^T tau
//   forward:    qdd_a = I_aa^-1 (T_a - C_a);  inverse: T_a = I_aa qdd_a + C_a.
// Everything in the world frame (sim/math/spatial.hpp conventions).
#pragma once

#include "sim/algorithm/graph_partition.hpp"

namespace loopsim {

namespace graph_detail {

// World centre of mass and world rotational inertia about it of body k.
inline void body_mass_world(const GraphMechanism& g, const GraphData& d, int k, Eigen::Vector3d& c,
                            Eigen::Matrix3d& Ic) {
  c = d.p[k] + d.R[k] * g.bodies[k].com;
  Ic = d.R[k] * g.bodies[k].inertia * d.R[k].transpose();
}

}  // namespace graph_detail

// d.M by the composite rigid body algorithm (needs graph_positions).
inline void graph_mass_matrix(const GraphMechanism& g, GraphData& d) {
  for (int k = 1; k < d.nb; ++k) {
    Eigen::Vector3d c;
    Eigen::Matrix3d Ic;
    graph_detail::body_mass_world(g, d, k, c, Ic);
    d.Ic[k] = SpatialInertia::from_body(g.bodies[k].mass, c, Ic);
  }
  d.M.setZero(d.n, d.n);
  for (auto it = d.order.rbegin(); it != d.order.rend(); ++it) {
    const GraphJoint& gj = g.joints[*it];
    const Vec6<double> F = d.Ic[gj.child] * Vec6<double>(d.S.col(*it));
    for (int j : d.path[gj.child]) d.M(j, *it) = d.M(*it, j) = d.S.col(j).dot(F);
    if (gj.parent != 0) d.Ic[gj.parent] += d.Ic[gj.child];
  }
}

// d.C: the tree efforts at qdd = 0 with gravity (needs graph_velocities).
// Newton-Euler at each centre of mass, the base accelerated by -gravity.
inline void graph_bias_forces(const GraphMechanism& g, GraphData& d, const Eigen::Vector3d& gravity) {
  for (int k = 1; k < d.nb; ++k) {
    Eigen::Vector3d c;
    Eigen::Matrix3d Ic;
    graph_detail::body_mass_world(g, d, k, c, Ic);
    const Eigen::Vector3d w = d.V[k].head<3>(), alpha = d.A0[k].head<3>();
    const Eigen::Vector3d v_c = d.V[k].tail<3>() + w.cross(c);
    const Eigen::Vector3d a_c = d.A0[k].tail<3>() - gravity + alpha.cross(c) + w.cross(v_c);
    const Eigen::Vector3d f = g.bodies[k].mass * a_c;
    d.F[k] << Ic * alpha + w.cross(Ic * w) + c.cross(f), f;
  }
  d.C.setZero(d.n);
  for (auto it = d.order.rbegin(); it != d.order.rend(); ++it) {
    const GraphJoint& gj = g.joints[*it];
    d.C[*it] = d.S.col(*it).dot(d.F[gj.child]);
    if (gj.parent != 0) d.F[gj.parent] += d.F[gj.child];
  }
}

// Everything kinematic at (q, qd_a): poses, Phi, A, rank and partition (found
// here the first time, or when d.partitioned is cleared), G, qd = G qd_a,
// motions, b and g. Throws SimulationError where A_p is singular.
inline void graph_kinematics(const GraphMechanism& g, GraphData& d, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd_a) {
  graph_positions(g, d, q);
  graph_constraints(g, d, false);
  if (!d.partitioned) {  // the rank and the rows it keeps are the partition's, until it is chosen again
    graph_constraint_rank(d);
    graph_partition(g, d);
  }
  if (static_cast<int>(d.dep.size()) != d.rank || !graph_rate_map(d))
    throw SimulationError("graph mechanism '" + g.name + "': the dependent coordinates' A_p is singular here");
  graph_velocities(g, d, d.G * qd_a);
  graph_constraints(g, d, true);
  graph_acceleration_bias(d);
}

// I_aa, C_a of the projected dynamics (needs graph_kinematics), eqs 9-14.
inline void graph_projected_terms(const GraphMechanism& g, GraphData& d, const Eigen::Vector3d& gravity) {
  graph_mass_matrix(g, d);
  graph_bias_forces(g, d, gravity);
  d.I_aa = d.G.transpose() * d.M * d.G;
  d.C_a = d.G.transpose() * (d.M * d.g + d.C);
}

// Forward dynamics: d.qdd_a = I_aa^-1 (T_a - C_a), T_a = G^T tau, and every
// tree acceleration d.qdd = G qdd_a + g. tau: the efforts of all n tree joints.
inline void graph_forward_dynamics(const GraphMechanism& g, GraphData& d, const Eigen::Vector3d& gravity,
                                   const Eigen::VectorXd& q, const Eigen::VectorXd& qd_a, const Eigen::VectorXd& tau) {
  graph_kinematics(g, d, q, qd_a);
  graph_projected_terms(g, d, gravity);
  d.T_a = d.G.transpose() * tau;
  d.llt.compute(d.I_aa);
  if (d.llt.info() != Eigen::Success)
    throw SimulationError("graph mechanism '" + g.name + "': I_aa is not positive definite");
  d.qdd_a = d.llt.solve(d.T_a - d.C_a);
  d.qdd = d.G * d.qdd_a + d.g;
}

// Inverse dynamics: the generalized forces T_a = I_aa qdd_a + C_a on the
// independent coordinates that produce qdd_a.
inline Eigen::VectorXd graph_inverse_dynamics(const GraphMechanism& g, GraphData& d, const Eigen::Vector3d& gravity,
                                              const Eigen::VectorXd& q, const Eigen::VectorXd& qd_a,
                                              const Eigen::VectorXd& qdd_a) {
  graph_kinematics(g, d, q, qd_a);
  graph_projected_terms(g, d, gravity);
  d.T_a = d.I_aa * qdd_a + d.C_a;
  return d.T_a;
}

// Kinetic plus potential energy at the tree state (q, qd): 0.5 qd^T M qd -
// sum m_k gravity . c_k. Runs graph_positions and graph_mass_matrix.
inline double graph_energy(const GraphMechanism& g, GraphData& d, const Eigen::Vector3d& gravity,
                           const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  graph_positions(g, d, q);
  graph_mass_matrix(g, d);
  double potential = 0.0;
  for (int k = 1; k < d.nb; ++k) {
    Eigen::Vector3d c;
    Eigen::Matrix3d Ic;
    graph_detail::body_mass_world(g, d, k, c, Ic);
    potential -= g.bodies[k].mass * gravity.dot(c);
  }
  return 0.5 * qd.dot(d.M * qd) + potential;
}

}  // namespace loopsim
