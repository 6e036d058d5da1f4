// Position constraint differentiation method, PCDM (paper section 3.1, eqs 15-20).
//
// The holonomic loop constraints f(phi) = 0 (eq 15) are, for every chain r > 1,
// the task rows of the platform pose carried by chain r minus the pose carried
// by chain 1 (closure_residual). Their derivatives are taken exactly by forward
// automatic differentiation of the same templated forward kinematics:
//   [G_a^p] = -[df/dp]^-1 [df/da]                                      (eq 18)
//   ([Gdot_a^p] phi_a_dot) = -[df/dp]^-1 (phi_dot^T [d2f/dphi2] phi_dot) (eq 20)
// The second directional derivative comes from one pass per chain with nested
// duals Dual<Dual<double>>, both parts seeded with r_phi_dot. No finite
// differences are used.
#pragma once

#include "sim/dual.hpp"
#include "sim/rate_maps.hpp"

namespace loopsim {

namespace pcdm_detail {
template <class S, int N>
Eigen::Matrix<S, N, 1> residual(const Mat3<S>& Rr, const Vec3<S>& or_, const Mat3<S>& R0, const Vec3<S>& o0) {
  ChainFrames<S, N> fr, f0;
  fr.R_P = Rr; fr.o_P = or_; f0.R_P = R0; f0.o_P = o0;
  return closure_residual<S, N>(fr, f0);
}
}  // namespace pcdm_detail

template <int N, class PhiVec>
void pcdm_first_order(const Model<N>& model, Data<N, double>& d, const PhiVec& phi) {
  using D1 = Dual<double>;
  using Q1 = Eigen::Matrix<D1, N, 1>;
  ChainFrames<D1, N> fd;
  // Column (r, j) of df/dphi: seed joint j of chain r.
  for (int r = 0; r < N; ++r) {
    for (int j = 0; j < N; ++j) {
      Q1 q;
      for (int i = 0; i < N; ++i) q[i] = D1(phi[model.phi_index(r, i)], i == j ? 1.0 : 0.0);
      chain_frames<D1, N>(model.chains[r], q, fd);
      const bool actuated = j == d.indep[r];
      for (int s = 1; s < N; ++s) {
        if (r != 0 && s != r) continue;  // chain r appears only in its own block row
        const ChainFrames<double, N>& fs = d.frames[s];
        const ChainFrames<double, N>& f0 = d.frames[0];
        Eigen::Matrix<D1, N, 1> e =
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
  d.luA.compute(d.A);
  d.rcond_mech = d.luA.rcond();
  d.G_ap = d.B;
  d.luA.solve_in_place(d.G_ap);  // eq 18
  external_first_order(model, d);
}

template <int N, class PhiVec>
void pcdm_second_order(const Model<N>& model, Data<N, double>& d, const PhiVec& phi) {
  using D1 = Dual<double>;
  using D2 = Dual<D1>;
  std::array<ChainFrames<D2, N>, N> f;
  for (int r = 0; r < N; ++r) {
    Eigen::Matrix<D2, N, 1> q;
    for (int i = 0; i < N; ++i) {
      const int k = model.phi_index(r, i);
      q[i] = D2(D1(phi[k], d.phid[k]), D1(d.phid[k], 0.0));
    }
    chain_frames<D2, N>(model.chains[r], q, f[r]);
  }
  typename Data<N, double>::VecP f2;  // phi_dot^T [d2f/dphi2] phi_dot
  for (int r = 1; r < N; ++r) {
    const Eigen::Matrix<D2, N, 1> e = pcdm_detail::residual<D2, N>(f[r].R_P, f[r].o_P, f[0].R_P, f[0].o_P);
    for (int i = 0; i < N; ++i) f2[(r - 1) * N + i] = e[i].d.d;
  }
  d.Gd_p = -f2;
  d.luA.solve_in_place(d.Gd_p);  // eq 20
  external_second_order(model, d);
}

}  // namespace loopsim
