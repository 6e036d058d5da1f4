// Open-chain dynamics of chain r (paper section 2.1, eqs 4-5):
//   rT_phi = [rI*_phiphi] r_phi_ddot + C(r_phi, r_phi_dot)
// [rI*] by the composite-rigid-body algorithm and C (centrifugal, Coriolis and
// gravity) by recursive Newton-Euler with r_phi_ddot = 0, both in world-frame
// spatial coordinates. Joints past the last massive link (a Stewart leg's
// spherical joint) have zero rows and columns and are skipped.
//
// The platform is not carried by any chain: its dynamics are written in the
// intermediate coordinates u (platform_dynamics) and enter the closed-chain
// model through [G_a^u] and H_a (closed_chain_dynamics.hpp). This keeps all
// chains alike (the paper's parallelism of eqs 13-14) and reuses the external
// kinematics of eqs 52-55, which the forward dynamics needs anyway.
#pragma once

#include "sim/model/data.hpp"

namespace loopsim {

// World-frame rotational inertia R I R^T of a body about its centre of mass:
// 6 entries of the symmetric result, 27 mults for a diagonal I (the link
// frame along the principal axes), 54 otherwise. Body: BodyModel, or a chain
// pack's (the same fields over lanes).
template <class S, class Body>
LOOPSIM_INLINE Mat3<S> world_inertia(const Mat3<S>& R, const Body& body) {
  Mat3<S> RI;
  if (body.inertia_diagonal) RI = R * body.inertia.diagonal().asDiagonal();
  else RI.noalias() = R * body.inertia;
  Mat3<S> I;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k <= i; ++k) I(i, k) = I(k, i) = RI.row(i).dot(R.row(k));
  return I;
}

// [rI*] and rC of one chain. Chain: ChainModel<N>, or a chain pack's, whose
// lanes are the chains side by side (chain_pack.hpp). body_com, if given,
// receives every body's world centre of mass (the potential energy's).
template <class S, int N, class Chain>
void chain_dynamics(const Chain& c, const ChainFrames<S, N>& f, const ChainMotion<S, N>& m, const Vec3<S>& gravity,
                    Eigen::Matrix<S, N, N>& M, Eigen::Matrix<S, N, 1>& C, Vec3<S>* body_com = nullptr) {
  M.setZero();
  C.setZero();
  SpatialInertiaT<S> Ic;             // composite inertia of links j..end
  Vec6<S> F = Vec6<S>::Zero();      // net force of links j..end, (n_O; f)
  for (int j = c.n_massive - 1; j >= 0; --j) {
    for (int b = 0; b < c.n_bodies; ++b) {
      const auto& body = c.bodies[b];
      if (body.link != j) continue;
      const Vec3<S> com = f.p[j] + f.R[j] * body.com;
      if (body_com) body_com[b] = com;
      const Mat3<S> Icw = world_inertia<S>(f.R[j], body);  // once per body and evaluation
      Ic += SpatialInertiaT<S>::from_body(body.mass, com, Icw);
      // Newton-Euler at the centre of mass, the base accelerated by -g:
      // f = m a_c, n_O = Ic alpha + w x (Ic w) + c x f
      const Vec3<S> w = m.V[j].template head<3>(), alpha = m.A[j].template head<3>();
      const Vec3<S> v_c = m.V[j].template tail<3>() + cross<S>(w, com);
      const Vec3<S> a_c = m.A[j].template tail<3>() - gravity + cross<S>(alpha, com) + cross<S>(w, v_c);
      const Vec3<S> fb = body.mass * a_c;
      F.template head<3>() += Icw * alpha + cross<S>(w, Vec3<S>(Icw * w)) + cross<S>(com, fb);
      F.template tail<3>() += fb;
    }
    C[j] = m.Sj[j].dot(F);
    Vec6<S> Fj;  // Ic S_j; for a prismatic S_j = (0; a): (h x a; m a)
    if (c.joints[j].type == JointType::Prismatic) {
      const Vec3<S> a = m.Sj[j].template tail<3>();
      Fj.template head<3>() = cross<S>(Ic.h, a);
      Fj.template tail<3>() = Ic.m * a;
    } else {
      Fj = Ic * m.Sj[j];
    }
    for (int i = 0; i <= j; ++i) M(i, j) = M(j, i) = m.Sj[i].dot(Fj);
  }
}

// Platform dynamics in u: F_u = M_u u_ddot + C_u, where u_dot is the classical
// twist (v_o, w) of the platform origin (its task rows for a planar mechanism)
// and F_u the generalized force conjugate to it.
template <int N>
void platform_dynamics(const BodyModel& P, const ChainFrames<double, N>& f0, const Eigen::Matrix<double, N, 1>& ud,
                       const Eigen::Vector3d& gravity, Eigen::Matrix<double, N, N>& M_u,
                       Eigen::Matrix<double, N, 1>& C_u) {
  constexpr auto rows = Model<N>::task_rows();
  Vec6<double> t = Vec6<double>::Zero();
  for (int i = 0; i < N; ++i) t[rows[i]] = ud[i];
  const Eigen::Vector3d w = t.tail<3>();
  const Eigen::Vector3d r = f0.R_P * P.com;
  const Eigen::Matrix3d Ic = f0.R_P * P.inertia * f0.R_P.transpose();
  const Eigen::Matrix3d rx = skew<double>(r);
  Mat6<double> M6;
  M6 << P.mass * Eigen::Matrix3d::Identity(), -P.mass * rx, P.mass * rx, Ic - P.mass * rx * rx;
  const Eigen::Vector3d Fb = P.mass * (w.cross(w.cross(r)) - gravity);
  Vec6<double> C6;
  C6 << Fb, w.cross(Ic * w) + r.cross(Fb);
  for (int i = 0; i < N; ++i) {
    C_u[i] = C6[rows[i]];
    for (int k = 0; k < N; ++k) M_u(i, k) = M6(rows[i], rows[k]);
  }
}

}  // namespace loopsim
