// Workspace of the general closed-chain path (graph_mechanism.hpp), sized
// once per mechanism by make_graph_data: the tree's order and paths, every
// body's pose and motion, the loop constraints (Phi, A, b), their rank and
// partition (G, g) and the tree and projected dynamics. The algorithms in
// sim/algorithm/graph_*.hpp write its named fields.
#pragma once

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>

#include "sim/math/spatial.hpp"
#include "sim/model/graph_mechanism.hpp"

namespace loopsim {

struct GraphSettings {
  // Relative threshold of the pivoted QR factorisations: a pivot counts as
  // nonzero when |pivot| > rank_tolerance * |largest pivot|.
  double rank_tolerance = 1e-10;
  double rcond_min = 1e-12;  // of A_p: below it the partition is singular here
};

// A frame fixed on a body: its world pose, its angular velocity and the
// classical velocity of its origin, their velocity-product accelerations, and
// the Jacobians of both (3 x n each).
struct FrameMotion {
  Eigen::Matrix3d R;
  Eigen::Vector3d p, w, v, alpha0, acc0;
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jw, Jv;
};

// The two frames of a cut and the relative position terms.
struct CutMotion {
  FrameMotion a, b;
  Eigen::Vector3d d, dd, ddd0;                  // p_b - p_a, its rate, its qdd = 0 acceleration
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jd;  // d(dd)/d(qd)
};

struct GraphData {
  int n = 0;   // tree coordinates
  int m = 0;   // constraint rows, redundant ones included
  int nb = 0;  // bodies, ground included
  // Topology (fixed): joints parents first, the parent joint of each body
  // (-1 for the ground) and each body's path of joints from the ground.
  std::vector<int> order;
  std::vector<int> parent_joint;
  std::vector<std::vector<int>> path;

  // Kinematics, world frame: body poses, spatial velocities (w; v_O) and
  // velocity-product accelerations (those at qdd = 0), joint motion subspaces.
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> p;
  std::vector<Vec6<double>> V, A0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> S;
  Eigen::VectorXd qd;  // all tree rates, G qd_a on a closed state

  // Loop constraints: residual Phi(q), Jacobian A = dPhi/dq, b = Adot qd.
  Eigen::VectorXd phi;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  int rank = 0, dof = 0;
  std::vector<int> rows;            // independent constraint rows
  std::vector<int> redundant_rows;  // dropped: dependent on `rows` here
  // Partition: independent coordinates (the actuated joints first), dependent
  // ones; qdot = G qdot_a and qddot = G qddot_a + g (eqs 48-50 in spirit).
  std::vector<int> indep, dep;
  bool partitioned = false;
  Eigen::MatrixXd G;
  Eigen::VectorXd g;
  double rcond_p = 0.0;

  // Tree dynamics M qdd + C = tau, and the projected ones (eqs 9-14).
  Eigen::MatrixXd M;
  Eigen::VectorXd C;
  Eigen::MatrixXd I_aa;
  Eigen::VectorXd C_a, T_a, qdd_a, qdd;
  std::vector<SpatialInertia> Ic;  // composite inertias
  std::vector<Vec6<double>> F;     // subtree forces (n_O; f)

  // Scratch, sized once: a cut's frames, A's independent rows at the
  // dependent and independent columns, G_p, and b's independent rows.
  CutMotion cut_motion;
  Eigen::MatrixXd A_p, A_a, G_p;
  Eigen::VectorXd rows_rhs;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_p;
  Eigen::LLT<Eigen::MatrixXd> llt;
  GraphSettings settings;
};

namespace graph_detail {

// Joints in an order where every joint's parent body is placed before it.
inline std::vector<int> topological_order(const GraphMechanism& g, const std::vector<int>& parent_joint) {
  const int nb = static_cast<int>(g.bodies.size());
  std::vector<int> order, depth(nb, -1);
  depth[0] = 0;
  auto body_depth = [&](int b) {
    int k = 0;
    for (int at = b; at != 0; at = g.joints[parent_joint[at]].parent) ++k;
    return k;
  };
  for (int b = 1; b < nb; ++b) depth[b] = body_depth(b);
  for (int level = 1; level < nb; ++level)
    for (size_t j = 0; j < g.joints.size(); ++j)
      if (depth[g.joints[j].child] == level) order.push_back(static_cast<int>(j));
  return order;
}

}  // namespace graph_detail

// Validates the mechanism and sizes every field.
inline GraphData make_graph_data(const GraphMechanism& g, const GraphSettings& settings = {}) {
  validate(g);
  GraphData d;
  d.settings = settings;
  d.n = g.coordinates();
  d.m = g.constraint_rows();
  d.nb = static_cast<int>(g.bodies.size());
  d.parent_joint.assign(d.nb, -1);
  for (int j = 0; j < d.n; ++j) d.parent_joint[g.joints[j].child] = j;
  d.order = graph_detail::topological_order(g, d.parent_joint);
  d.path.assign(d.nb, {});
  for (int j : d.order) {
    const GraphJoint& gj = g.joints[j];
    d.path[gj.child] = d.path[gj.parent];
    d.path[gj.child].push_back(j);
  }
  d.R.assign(d.nb, Eigen::Matrix3d::Identity());
  d.p.assign(d.nb, Eigen::Vector3d::Zero());
  d.V.assign(d.nb, Vec6<double>::Zero());
  d.A0.assign(d.nb, Vec6<double>::Zero());
  d.S = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, d.n);
  d.qd = Eigen::VectorXd::Zero(d.n);
  d.phi = Eigen::VectorXd::Zero(d.m);
  d.A = Eigen::MatrixXd::Zero(d.m, d.n);
  d.b = Eigen::VectorXd::Zero(d.m);
  d.M = Eigen::MatrixXd::Zero(d.n, d.n);
  d.C = Eigen::VectorXd::Zero(d.n);
  d.qdd = Eigen::VectorXd::Zero(d.n);
  d.g = Eigen::VectorXd::Zero(d.n);
  d.Ic.assign(d.nb, SpatialInertia{});
  for (FrameMotion* f : {&d.cut_motion.a, &d.cut_motion.b}) {
    f->Jw.setZero(3, d.n);
    f->Jv.setZero(3, d.n);
  }
  d.cut_motion.Jd.setZero(3, d.n);
  d.F.assign(d.nb, Vec6<double>::Zero());
  return d;
}

}  // namespace loopsim
