// Position constraint differentiation method, PCDM (paper section 3.1, eqs 15-20).
//
// The holonomic loop constraints f(phi) = 0 (eq 15) are, for every chain r > 1,
// the task rows of the platform pose carried by chain r minus the pose carried
// by chain 1 (closure_residual). Their derivatives are taken exactly by forward
// automatic differentiation of the same templated forward kinematics:
//   [G_a^p] = -[df/dp]^-1 [df/da]                                      (eq 18)
//   ([Gdot_a^p] phi_a_dot) = -[df/dp]^-1 (phi_dot^T [d2f/dphi2] phi_dot) (eq 20)
// Column (r, j) of [df/dphi] is one dual-number pass of chain r seeded at
// joint j; it starts at joint j from the stored frames of link j-1, since
// nothing before joint j depends on q_j. The second directional derivative
// comes from one pass per chain with nested duals Dual<Dual<S>>, both parts
// seeded with r_phi_dot. No finite differences are used.
//
// Generic in the scalar S (double, or the counting scalar of op_count.hpp):
// `loopsim bench --op-counts` counts these very functions. Needs d.frames of
// every chain at phi (forward_dynamics.hpp computes them first).
#pragma once

#include "sim/math/dual.hpp"
#include "sim/algorithm/rate_maps.hpp"

namespace loopsim {

namespace pcdm_detail {
template <class S, int N>
Eigen::Matrix<S, N, 1> residual(const Mat3<S>& Rr, const Vec3<S>& or_, const Mat3<S>& R0, const Vec3<S>& o0) {
  ChainFrames<S, N> fr, f0;
  fr.R_P = Rr; fr.o_P = or_; f0.R_P = R0; f0.o_P = o0;
  return closure_residual<S, N>(fr, f0);
}
}  // namespace pcdm_detail

// [A] = [df/dp] and [B] = -[df/da] (eq 16), by N_phi dual-number passes.
template <int N, class S, class PhiVec>
void pcdm_constraint_jacobian(const Model<N>& model, Data<N, S>& d, const PhiVec& phi) {
  using D1 = Dual<S>;
  ChainFrames<D1, N> fd;
  for (int r = 0; r < N; ++r) {
    const ChainFrames<S, N>& fr = d.frames[r];
    for (int j = 0; j < N; ++j) {
      Eigen::Matrix<D1, N, 1> q;
      for (int i = j; i < N; ++i) q[i] = D1(S(phi[model.phi_index(r, i)]), S(i == j ? 1.0 : 0.0));
      if (j == 0) chain_frames<D1, N>(model.chains[r], q, fd);
      else
        chain_frames_from<D1, N>(model.chains[r], q, j, fr.R[j - 1].template cast<D1>(),
                                 fr.p[j - 1].template cast<D1>(), fd);
      const bool actuated = j == d.indep[r];
      for (int s = 1; s < N; ++s) {
        if (r != 0 && s != r) continue;  // chain r appears only in its own block row
        const ChainFrames<S, N>& fs = d.frames[s];
        const ChainFrames<S, N>& f0 = d.frames[0];
        const Eigen::Matrix<D1, N, 1> e =
            r == 0 ? pcdm_detail::residual<D1, N>(fs.R_P.template cast<D1>(), fs.o_P.template cast<D1>(), fd.R_P, fd.o_P)
                   : pcdm_detail::residual<D1, N>(fd.R_P, fd.o_P, f0.R_P.template cast<D1>(), f0.o_P.template cast<D1>());
        const int row = (s - 1) * N;
        for (int i = 0; i < N; ++i) {
          if (actuated) d.B(row + i, r) = -e[i].d;  // B = -[df/da]
          else d.A(row + i, d.passive_index(r, j)) = e[i].d;  // A = [df/dp]
        }
      }
    }
  }
}

// [G_a^p] = [df/dp]^-1 [B] (eq 18); the LU of [df/dp] stays for eq 20.
template <int N, class S>
void pcdm_solve_first_order(Data<N, S>& d) {
  d.luA.compute(d.A);
  d.rcond_mech = d.luA.rcond();
  d.G_ap = d.B;
  d.luA.solve_in_place(d.G_ap);
}

template <int N, class S, class PhiVec>
void pcdm_first_order(const Model<N>& model, Data<N, S>& d, const PhiVec& phi) {
  pcdm_constraint_jacobian(model, d, phi);
  pcdm_solve_first_order(d);
  external_first_order(model, d);
}

// d.Gd_p <- phi_dot^T [d2f/dphi2] phi_dot, one nested-dual pass per chain.
template <int N, class S, class PhiVec>
void pcdm_constraint_curvature(const Model<N>& model, Data<N, S>& d, const PhiVec& phi) {
  using D1 = Dual<S>;
  using D2 = Dual<D1>;
  std::array<ChainFrames<D2, N>, N> f;
  for (int r = 0; r < N; ++r) {
    Eigen::Matrix<D2, N, 1> q;
    for (int i = 0; i < N; ++i) {
      const int k = model.phi_index(r, i);
      q[i] = D2(D1(S(phi[k]), d.phid[k]), D1(d.phid[k], S(0.0)));
    }
    chain_frames<D2, N>(model.chains[r], q, f[r]);
  }
  for (int r = 1; r < N; ++r) {
    const Eigen::Matrix<D2, N, 1> e = pcdm_detail::residual<D2, N>(f[r].R_P, f[r].o_P, f[0].R_P, f[0].o_P);
    for (int i = 0; i < N; ++i) d.Gd_p[(r - 1) * N + i] = e[i].d.d;
  }
}

template <int N, class S, class PhiVec>
void pcdm_second_order(const Model<N>& model, Data<N, S>& d, const PhiVec& phi) {
  pcdm_constraint_curvature(model, d, phi);
  d.Gd_p = -d.Gd_p;
  d.luA.solve_in_place(d.Gd_p);  // eq 20
  external_second_order(model, d);
}

}  // namespace loopsim
