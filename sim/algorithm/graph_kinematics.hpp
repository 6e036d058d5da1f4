// Forward kinematics of a graph mechanism's spanning tree (graph_mechanism.hpp):
// every body's pose, the joints' world-frame motion subspaces (the columns of
// the bodies' spatial Jacobians) and, for given rates, every body's spatial
// velocity and velocity-product acceleration (the acceleration at qdd = 0,
// the H of the paper's eq 3 for each body). Spatial vectors follow
// sim/math/spatial.hpp: (w; v_O), world frame.
#pragma once

#include "sim/math/spatial.hpp"
#include "sim/model/graph_data.hpp"

namespace loopsim {

// Body poses and the motion subspaces S at q (joint frame: parent frame by the
// origin; child frame: the joint frame turned about, or slid along, the axis).
inline void graph_positions(const GraphMechanism& g, GraphData& d, const Eigen::VectorXd& q) {
  for (int j : d.order) {
    const GraphJoint& gj = g.joints[j];
    const Eigen::Matrix3d Rj = d.R[gj.parent] * gj.origin.R;
    const Eigen::Vector3d pj = d.p[gj.parent] + d.R[gj.parent] * gj.origin.p;
    const Eigen::Vector3d w = Rj * gj.axis;
    if (gj.type == JointType::Revolute) {
      d.R[gj.child] = Rj * axis_rotation<double>(gj.axis, std::sin(q[j]), std::cos(q[j]));
      d.p[gj.child] = pj;
      d.S.col(j) << w, pj.cross(w);
    } else {
      d.R[gj.child] = Rj;
      d.p[gj.child] = pj + w * q[j];
      d.S.col(j) << Eigen::Vector3d::Zero(), w;
    }
  }
}

// Spatial velocities V and velocity-product accelerations A0 of every body at
// the tree rates qd (needs graph_positions): V_c = V_p + S qd,
// A0_c = A0_p + V_c x (S qd), as the fixed-size chain_velocity.
inline void graph_velocities(const GraphMechanism& g, GraphData& d, const Eigen::VectorXd& qd) {
  d.qd = qd;
  for (int j : d.order) {
    const GraphJoint& gj = g.joints[j];
    const Vec6<double> sq = d.S.col(j) * qd[j];
    d.V[gj.child] = d.V[gj.parent] + sq;
    d.A0[gj.child] = d.A0[gj.parent] + motion_cross<double>(d.V[gj.child], sq);
  }
}

// The spatial Jacobian of a body, 6 x n: V_body = J qd.
inline void body_jacobian(const GraphData& d, int body, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  J.setZero(6, d.n);
  for (int j : d.path[body]) J.col(j) = d.S.col(j);
}

// The frame `local` of `body`: v_o = v_O + w x o and
// a_o = A_lin + A_ang x o + w x v_o (spatial.hpp).
inline void frame_motion(const GraphData& d, int body, const Pose& local, FrameMotion& f) {
  f.R = d.R[body] * local.R;
  f.p = d.p[body] + d.R[body] * local.p;
  const Vec6<double>& V = d.V[body];
  const Vec6<double>& A = d.A0[body];
  f.w = V.head<3>();
  f.v = V.tail<3>() + f.w.cross(f.p);
  f.alpha0 = A.head<3>();
  f.acc0 = A.tail<3>() + f.alpha0.cross(f.p) + f.w.cross(f.v);
  f.Jw.setZero(3, d.n);
  f.Jv.setZero(3, d.n);
  for (int j : d.path[body]) {
    f.Jw.col(j) = d.S.col(j).head<3>();
    f.Jv.col(j) = d.S.col(j).tail<3>() - f.p.cross(Eigen::Vector3d(d.S.col(j).head<3>()));
  }
}

}  // namespace loopsim
