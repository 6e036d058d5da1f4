// Position-level loop closure.
//
// project_to_closure: Newton iteration on the dependent joints phi_p, with the
//   actuated joints held, until every chain carries the platform to the same
//   pose as chain 1 (the residual of eq 15). Started from the current phi it
//   follows the assembly branch by continuity, also through a chain's full
//   extension. The Newton matrix is [df/dp] = -[A], HOCM's [A] of eq 27;
//   each correction is solved chain by chain (closure_step_by_chains), or
//   with the dense LU of [A] (hocm_assemble) near a chain singularity.
// solve_chain_ik: each chain's inverse kinematics from a platform pose (Newton
//   on the chain's N joints from the mechanism file's seed).
// assemble: a closed configuration from the home pose or from actuated values.
#pragma once

#include "sim/algorithm/forward_dynamics.hpp"
#include "sim/model/scale.hpp"

namespace loopsim {

struct ClosureResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // largest |f_i| at exit, positions in units of Model::length (scale.hpp)
};

// Largest closure residual over the cut joints, positions in units of the
// mechanism's length (scale.hpp), orientations in rad.
template <int N>
double closure_residual_norm(const Model<N>& model, const Data<N>& d, Eigen::Matrix<double, Dims<N>::NP, 1>* f = nullptr) {
  double worst = 0.0;
  for (int r = 1; r < N; ++r) {
    const Eigen::Matrix<double, N, 1> e = closure_residual<double, N>(d.frames[r], d.frames[0]);
    if (f) f->template segment<N>((r - 1) * N) = e;
    const double size = residual_size(model, e);
    if (!(size <= worst)) worst = size;  // NaN propagates
  }
  return worst;
}

// One Newton correction of the dependent joints, [A] dp = f, by intermediate
// coordinates (ICTM's structure, eqs 34-45): chain r must move its end by
// dx_r = c - f_r (f_0 = 0) for a common c, so dp_r = [rG_phi^u]^-1 (c - f_r)
// with the independent joint's component zero: G c = b with G's row r that
// joint's row of [rG_phi^u]^-1 and b_r = that row . f_r. N_L + 1 small
// inversions instead of the N_p x N_p LU; false (dp untouched) when a chain
// Jacobian or G is ill-conditioned (then the dense LU is used).
template <int N>
bool closure_step_by_chains(const Model<N>& model, const Data<N>& d,
                            const Eigen::Matrix<double, Dims<N>::NP, 1>& f, Eigen::Matrix<double, Dims<N>::NP, 1>& dp,
                            double rcond_min = 1e-6) {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  std::array<MatN, N> Jinv;
  MatN G, G_inv;
  VecN b;
  for (int r = 0; r < N; ++r) {
    if (!(chain_jacobian_inverse(model.chains[r], d.frames[r], d.J[r], Jinv[r]) >= rcond_min)) return false;
    G.row(r) = Jinv[r].row(d.indep[r]);
    b[r] = r == 0 ? 0.0 : G.row(r).dot(f.template segment<N>((r - 1) * N));
  }
  if (!(SmallLU<double, N>::invert(G, G_inv) >= rcond_min)) return false;
  const VecN c = G_inv * b;
  for (int r = 0; r < N; ++r) {
    const VecN dq = Jinv[r] * (r == 0 ? c : VecN(c - f.template segment<N>((r - 1) * N)));
    for (int j = 0; j < N; ++j)
      if (j != d.indep[r]) dp[d.passive_index(r, j)] = dq[j];
  }
  return true;
}

// closure_step_by_chains from an ICTM first-order evaluation on the chain
// pack (rc: its worst chain's reciprocal condition number): the rows of the
// chain inverses are already in [G_u^a] (G above) and [G_u^p].
template <int N>
bool closure_step_packed(const Model<N>& model, const Data<N>& d, double rc,
                         const Eigen::Matrix<double, Dims<N>::NP, 1>& f, Eigen::Matrix<double, Dims<N>::NP, 1>& dp,
                         double rcond_min = 1e-6) {
  using MatN = Eigen::Matrix<double, N, N>;
  using VecN = Eigen::Matrix<double, N, 1>;
  if (!(rc >= rcond_min)) return false;
  VecN b;
  for (int r = 0; r < N; ++r) b[r] = r == 0 ? 0.0 : d.G_ua.row(r).dot(f.template segment<N>((r - 1) * N));
  MatN G_inv;
  const double rc_G = model.pack->invert ? model.pack->invert(d.G_ua, G_inv) : SmallLU<double, N>::invert(d.G_ua, G_inv);
  if (!(rc_G >= rcond_min)) return false;
  const VecN c = G_inv * b;
  for (int r = 0; r < N; ++r) {
    const VecN x = r == 0 ? c : VecN(c - f.template segment<N>((r - 1) * N));
    for (int j = 0; j < N; ++j)
      if (j != d.indep[r]) dp[d.passive_index(r, j)] = d.G_up.row(d.passive_index(r, j)).dot(x);
  }
  return true;
}

template <int N>
ClosureResult project_to_closure(const Model<N>& model, Data<N>& d, PhiVector<N>& phi, double tol = 1e-14,
                                 int max_iterations = 30) {
  using VecP = Eigen::Matrix<double, Dims<N>::NP, 1>;
  ClosureResult res;
  VecP f;
  double previous = 1e300;
  // Newton: [df/dp] dp = -f with [df/dp] = -[A] (HOCM's eq 27 matrix), so [A] dp = f
  // chain by chain where that is cheaper: N_L + 1 inversions of N x N
  // (n^3 each) against one LU of N_p x N_p (N_p^3 / 3): the Stewart platform
  // (1512 against 9000 mults), not the shoulder (108 against 72). With the
  // chain pack the chain inversions are those of an ICTM evaluation's.
  constexpr bool by_chains = (N + 1) * N * N * N < Dims<N>::NP * Dims<N>::NP * Dims<N>::NP / 3;
  const bool packed = by_chains && model.pack;
  for (int it = 0; it <= max_iterations; ++it) {
    double rc = 0.0;
    if (packed) {
      rc = model.pack->first_order(model, d, phi.data());
      d.packed = true;
      d.body_com_fresh = false;
    } else {
      open_chain_positions(model, d, phi);
    }
    res.residual = closure_residual_norm(model, d, &f);
    res.iterations = it;
    if (!(res.residual == res.residual)) return res;  // NaN
    if (res.residual <= tol) { res.converged = true; return res; }
    if (it > 3 && res.residual >= previous) {  // round-off floor reached
      res.converged = res.residual < 1e3 * tol;
      return res;
    }
    previous = res.residual;
    VecP dp;
    const bool stepped =
        by_chains && (packed ? closure_step_packed(model, d, rc, f, dp) : closure_step_by_chains(model, d, f, dp));
    if (!stepped) {
      if (packed) open_chain_positions(model, d, phi);  // the dense LU needs every [rG_phi^u]
      hocm_assemble(d);
      d.luA.compute(d.A);
      dp = f;
      d.luA.solve_in_place(dp);
    }
    int k = 0;  // d.passive_index(r, j), counted
    for (int r = 0; r < N; ++r)
      for (int j = 0; j < N; ++j)
        if (j != d.indep[r]) phi[model.phi_index(r, j)] += dp[k++];
  }
  return res;
}

// Newton on chain r's joints so that it carries the platform to pose X
// (tolerances in the units of scale.hpp).
template <int N>
ClosureResult solve_chain_ik(const Model<N>& model, int r, const Pose& X, Eigen::Matrix<double, N, 1>& q,
                             double tol = 1e-14, int max_iterations = 100) {
  const ChainModel<N>& c = model.chains[r];
  ClosureResult res;
  ChainFrames<double, N> f, target;
  ChainMotion<double, N> m;
  Eigen::Matrix<double, N, N> J;
  target.R_P = X.R;
  target.o_P = X.p;
  for (int it = 0; it <= max_iterations; ++it) {
    chain_frames<double, N>(c, q, f);
    const Eigen::Matrix<double, N, 1> e = closure_residual<double, N>(f, target);
    res.residual = residual_size(model, e);
    res.iterations = it;
    if (!(res.residual == res.residual)) return res;
    if (res.residual <= tol) { res.converged = true; return res; }
    chain_jacobian(c, f, m, J);
    Eigen::Matrix<double, N, 1> dq = J.fullPivLu().solve(e);
    double step = 0.0;
    for (int j = 0; j < N; ++j) {
      const double a = std::abs(dq[j]) / joint_unit(model, r, j);
      if (!(a <= step)) step = a;  // NaN propagates
    }
    if (!(step == step)) return res;
    if (step > 0.3) dq *= 0.3 / step;  // damped far from the solution: 0.3 rad, 0.3 L
    q -= dq;
  }
  res.converged = res.residual < 1e-12;
  return res;
}

}  // namespace loopsim
