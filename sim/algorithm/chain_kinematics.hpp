// Open-chain kinematics of chain r (paper section 2.1, eqs 1-3).
//
//   u_dot  = [rG_phi^u] r_phi_dot                       (eq 1)
//   u_ddot = [rG_phi^u] r_phi_ddot + H(r_phi, r_phi_dot) (eq 3)
//
// chain_frames() is generic in the scalar type so that PCDM differentiates the
// very same forward kinematics with dual numbers, and the operation counts run
// it with a counting scalar.
#pragma once

#include <array>
#include <type_traits>

#include "sim/model/chain_state.hpp"
#include "sim/model/model.hpp"
#include "sim/math/sincos.hpp"
#include "sim/math/spatial.hpp"

namespace loopsim {

// R <- R * Rot(e_axis, q) with (c, s) = (cos q, sin q): only two columns change.
template <class S>
LOOPSIM_INLINE void rotate_about_local_axis(Mat3<S>& R, int axis, const S& c, const S& s) {
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  const Vec3<S> ca = R.col(a), cb = R.col(b);
  R.col(a) = c * ca + s * cb;
  R.col(b) = c * cb - s * ca;
}

// sin and cos of the joint angles of one chain, computed for all of them at
// once (open_chain_positions: every chain's in one vector loop, sincos.hpp).
// T is double, or the lanes of the chains side by side (chain_pack.hpp).
template <class T>
struct JointTrigT {
  const T* s = nullptr;
  const T* c = nullptr;
};
using JointTrig = JointTrigT<double>;

template <class S>
LOOPSIM_INLINE void joint_sin_cos(const S& q, S& s, S& c) {
  using std::cos;
  using std::sin;
  s = sin(q);
  c = cos(q);
}
LOOPSIM_INLINE void joint_sin_cos(const double& q, double& s, double& c) { sin_cos(q, s, c); }

// Joint j's own motion, from its joint frame (R, p): the world axis, then R
// turned by a revolute's angle or p moved along a prismatic's axis; f.R[j],
// f.p[j], f.axis[j] stored. trig: the joints' sin and cos, if already computed.
// Joint: JointModel, or the same fields over the lanes of a chain pack.
template <class S, int N, class QVec, class Joint, class T>
LOOPSIM_INLINE void joint_step(const Joint& jm, const QVec& q, int j, JointTrigT<T> trig, Mat3<S>& R, Vec3<S>& p,
                               ChainFrames<S, N>& f) {
  const Vec3<S> w = jm.axis_index >= 0 ? Vec3<S>(R.col(jm.axis_index) * S(jm.axis_sign))
                                       : Vec3<S>(R * jm.axis.template cast<S>());
  if (jm.type == JointType::Revolute) {
    S sq = S(0.0), cq = S(1.0);
    if (trig.s) {
      sq = S(trig.s[j]);
      cq = S(trig.c[j]);
    } else if constexpr (std::is_same_v<T, double>) {  // a chain pack always gives its sines
      joint_sin_cos(S(q[j]), sq, cq);
    }
    // about +-e_k: sin(+-q) = +-sin q exactly
    if (jm.axis_index >= 0) rotate_about_local_axis<S>(R, jm.axis_index, cq, sq * S(jm.axis_sign));
    else R = (R * axis_rotation<S>(jm.axis, sq, cq)).eval();
  } else {
    p += w * S(q[j]);
  }
  f.R[j] = R;
  f.p[j] = p;
  f.axis[j] = w;
}

// Joints first..N-1 only (first >= 1), from the pose (R, p) of link first-1;
// f.R, f.p, f.axis before `first` are left as they are. PCDM's dual pass
// seeded at joint j starts here: nothing before joint j depends on q_j.
// Chain: ChainModel<N>, or a chain pack's (chain_pack_kernels.hpp).
template <class S, int N, class QVec, class Chain = ChainModel<N>, class T = double>
void chain_frames_from(const Chain& c, const QVec& q, int first, Mat3<S> R, Vec3<S> p, ChainFrames<S, N>& f,
                       JointTrigT<T> trig = {}) {
  for (int j = first; j < N; ++j) {
    const auto& jm = c.joints[j];
    if (jm.t0_axis >= 0) p += R.col(jm.t0_axis) * S(jm.t0[jm.t0_axis]);  // joint frame origin
    else if (!jm.t0_zero) p += R * jm.t0.template cast<S>();
    if (jm.R0_permutation) {  // columns of R permuted and signed: no products
      const Mat3<S> Rp = R;
      for (int k = 0; k < 3; ++k)
        R.col(k) = jm.R0_sign[k] > 0 ? Vec3<S>(Rp.col(jm.R0_column[k])) : Vec3<S>(-Rp.col(jm.R0_column[k]));
    } else if (!jm.R0_identity) {
      R = (R * jm.R0.template cast<S>()).eval();  // joint frame orientation
    }
    joint_step<S, N>(jm, q, j, trig, R, p, f);
  }
  if (c.R_end_identity) f.R_P = R;
  else f.R_P = R * c.R_end.template cast<S>();
  f.o_P = p + R * c.t_end.template cast<S>();
}

// The whole chain from the base, whose frame is the world's: the first joint
// frame is (R0, t0) itself, no products.
template <class S, int N, class QVec, class Chain = ChainModel<N>, class T = double>
void chain_frames(const Chain& c, const QVec& q, ChainFrames<S, N>& f, JointTrigT<T> trig = {}) {
  Mat3<S> R = c.joints[0].R0.template cast<S>();
  Vec3<S> p = c.joints[0].t0.template cast<S>();
  joint_step<S, N>(c.joints[0], q, 0, trig, R, p, f);
  chain_frames_from<S, N, QVec, Chain, T>(c, q, 1, R, p, f, trig);
}

// Spatial motion subspace of joint j, (w; v_O) in the world frame.
template <class S, int N, class Chain>
LOOPSIM_INLINE Vec6<S> joint_motion(const Chain& c, const ChainFrames<S, N>& f, int j) {
  Vec6<S> s;
  if (c.joints[j].type == JointType::Revolute) {
    s.template head<3>() = f.axis[j];
    s.template tail<3>() = cross<S>(f.p[j], f.axis[j]);
  } else {
    s.template head<3>().setZero();
    s.template tail<3>() = f.axis[j];
  }
  return s;
}

// Task rows of the classical twist at point o of a spatial motion vector.
template <class S, int N>
LOOPSIM_INLINE Eigen::Matrix<S, N, 1> task_twist(const Vec6<S>& V, const Vec3<S>& o) {
  Vec6<S> t;
  t.template head<3>() = V.template tail<3>() + cross<S>(V.template head<3>(), o);
  t.template tail<3>() = V.template head<3>();
  constexpr auto rows = Model<N>::task_rows();
  Eigen::Matrix<S, N, 1> u;
  for (int i = 0; i < N; ++i) u[i] = t[rows[i]];
  return u;
}

// Jacobian [rG_phi^u] (eq 2): column j is the task twist of joint j at o_P.
template <class S, int N, class Chain>
void chain_jacobian(const Chain& c, const ChainFrames<S, N>& f, ChainMotion<S, N>& m, Eigen::Matrix<S, N, N>& J) {
  for (int j = 0; j < N; ++j) {
    m.Sj[j] = joint_motion(c, f, j);
    J.col(j) = task_twist<S, N>(m.Sj[j], f.o_P);
  }
}

// Link velocities and H(r_phi, r_phi_dot) (eq 3): the platform-origin
// acceleration produced by the joint rates alone. Needs m.Sj from chain_jacobian.
template <class S, int N, class QdVec>
void chain_velocity(const ChainFrames<S, N>& f, const QdVec& qd, ChainMotion<S, N>& m,
                    Eigen::Matrix<S, N, 1>& H) {
  // V = (w; v) and A = (aw; av) accumulated joint by joint in 3-vectors:
  // A += V x (S_j qd_j), the motion cross product written out.
  Vec3<S> w = Vec3<S>::Zero(), v = Vec3<S>::Zero(), aw = Vec3<S>::Zero(), av = Vec3<S>::Zero();
  for (int j = 0; j < N; ++j) {
    const S q = S(qd[j]);
    const Vec3<S> sw = m.Sj[j].template head<3>() * q, sv = m.Sj[j].template tail<3>() * q;
    w += sw;
    v += sv;
    aw += cross<S>(w, sw);
    av += cross<S>(w, sv) + cross<S>(v, sw);
    m.V[j].template head<3>() = w;
    m.V[j].template tail<3>() = v;
    m.A[j].template head<3>() = aw;
    m.A[j].template tail<3>() = av;
  }
  // Classical acceleration of the platform origin: a_o = A_lin + A_ang x o + w x v_o.
  const Vec3<S> v_o = v + cross<S>(w, f.o_P);
  Vec6<S> a;
  a.template head<3>() = av + cross<S>(aw, f.o_P) + cross<S>(w, v_o);
  a.template tail<3>() = aw;
  constexpr auto rows = Model<N>::task_rows();
  for (int i = 0; i < N; ++i) H[i] = a[rows[i]];
}

// Position-level loop-closure residual of chain r against chain 0: task rows
// of (o_r - o_0, rotation_error(R_r, R_0)). This is f(phi) of eq 15 for PCDM
// and the residual that loop_closure drives to zero.
template <class S, int N>
Eigen::Matrix<S, N, 1> closure_residual(const ChainFrames<S, N>& fr, const ChainFrames<S, N>& f0) {
  Vec6<S> e;
  e.template head<3>() = fr.o_P - f0.o_P;
  e.template tail<3>() = rotation_error<S>(fr.R_P, f0.R_P);
  constexpr auto rows = Model<N>::task_rows();
  Eigen::Matrix<S, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = e[rows[i]];
  return out;
}

}  // namespace loopsim
