// Loop constraints of a graph mechanism: the residual Phi(q) of every cut
// (the rows listed in graph_mechanism.hpp), its exact Jacobian A = dPhi/dq
// and the acceleration bias b = Adot qd, so that Phi_ddot = A qdd + b. These
// are the paper's position, velocity and acceleration loop constraints
// (eqs 15-17 for one platform; here for any cut of a spanning tree).
//
// Every row is one of two scalar forms, each differentiated exactly:
//   position row  phi = U . d,  U = R_a u (u fixed in frame a), d = p_b - p_a
//   dot row       phi = c U . W, U = R_a u, W = R_b w (w fixed in frame b)
// A rotation row about axis i of frame a is
//   0.5 (e_k,a . e_j,b - e_j,a . e_k,b), (i, j, k) cyclic,
// which is zero when the frames are aligned and whose rate there is the
// relative angular velocity (w_b - w_a) . e_i.
#pragma once

#include "sim/algorithm/graph_kinematics.hpp"

namespace loopsim {

namespace graph_detail {

// Rate and qdd = 0 acceleration of a unit vector U fixed in a frame of
// angular velocity w: Udot = w x U, Uddot0 = alpha0 x U + w x (w x U).
inline Eigen::Vector3d turned_rate(const FrameMotion& f, const Eigen::Vector3d& U) { return f.w.cross(U); }
inline Eigen::Vector3d turned_acc0(const FrameMotion& f, const Eigen::Vector3d& U) {
  return f.alpha0.cross(U) + f.w.cross(f.w.cross(U));
}

// Row i: phi = U . d with U the axis `axis` of frame a.
inline void position_row(const CutMotion& c, int axis, int i, GraphData& d, bool with_bias) {
  const Eigen::Vector3d U = c.a.R.col(axis);
  d.phi[i] = U.dot(c.d);
  d.A.row(i) = U.cross(c.d).transpose() * c.a.Jw + U.transpose() * c.Jd;
  if (with_bias)
    d.b[i] = turned_acc0(c.a, U).dot(c.d) + 2.0 * turned_rate(c.a, U).dot(c.dd) + U.dot(c.ddd0);
}

// Row i gains coef * (axis ua of frame a) . (axis wb of frame b).
inline void add_dot_term(const CutMotion& c, int ua, int wb, double coef, int i, GraphData& d, bool with_bias) {
  const Eigen::Vector3d U = c.a.R.col(ua), W = c.b.R.col(wb);
  d.phi[i] += coef * U.dot(W);
  d.A.row(i) += coef * U.cross(W).transpose() * (c.a.Jw - c.b.Jw);
  if (with_bias)
    d.b[i] += coef * (turned_acc0(c.a, U).dot(W) + 2.0 * turned_rate(c.a, U).dot(turned_rate(c.b, W)) +
                      U.dot(turned_acc0(c.b, W)));
}

inline void clear_row(int i, GraphData& d, bool with_bias) {
  d.phi[i] = 0.0;
  d.A.row(i).setZero();
  if (with_bias) d.b[i] = 0.0;
}

inline void dot_row(const CutMotion& c, int ua, int wb, int i, GraphData& d, bool with_bias) {
  clear_row(i, d, with_bias);
  add_dot_term(c, ua, wb, 1.0, i, d, with_bias);
}

inline void rotation_row(const CutMotion& c, int axis, int i, GraphData& d, bool with_bias) {
  const int j = (axis + 1) % 3, k = (axis + 2) % 3;
  clear_row(i, d, with_bias);
  add_dot_term(c, k, j, 0.5, i, d, with_bias);
  add_dot_term(c, j, k, -0.5, i, d, with_bias);
}

// The rows of one cut from row `first` on (order as in graph_mechanism.hpp).
inline void cut_rows_at(const GraphCut& cut, const CutMotion& c, int first, GraphData& d, bool with_bias) {
  int i = first;
  const int n_position = cut.kind == CutKind::Prismatic || cut.kind == CutKind::Planar3 ? 2 : 3;
  for (int k = 0; k < n_position; ++k) position_row(c, k, i++, d, with_bias);
  switch (cut.kind) {
    case CutKind::Weld:
    case CutKind::Prismatic:
      for (int k = 0; k < 3; ++k) rotation_row(c, k, i++, d, with_bias);
      break;
    case CutKind::Revolute:
      dot_row(c, 0, 2, i++, d, with_bias);
      dot_row(c, 1, 2, i++, d, with_bias);
      break;
    case CutKind::Universal: dot_row(c, 2, 2, i++, d, with_bias); break;
    case CutKind::Planar3: rotation_row(c, 2, i++, d, with_bias); break;
    case CutKind::Point: break;
  }
}

}  // namespace graph_detail

// Phi and A at the poses of graph_positions; with_bias also b, which needs the
// motions of graph_velocities.
inline void graph_constraints(const GraphMechanism& g, GraphData& d, bool with_bias) {
  CutMotion& c = d.cut_motion;
  int first = 0;
  for (const GraphCut& cut : g.cuts) {
    frame_motion(d, cut.body_a, cut.frame_a, c.a);
    frame_motion(d, cut.body_b, cut.frame_b, c.b);
    c.d = c.b.p - c.a.p;
    c.dd = c.b.v - c.a.v;
    c.ddd0 = c.b.acc0 - c.a.acc0;
    c.Jd = c.b.Jv - c.a.Jv;
    graph_detail::cut_rows_at(cut, c, first, d, with_bias);
    first += cut_rows(cut.kind);
  }
}

}  // namespace loopsim
