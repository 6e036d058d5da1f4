// Position-level loop closure.
//
// project_to_closure: Newton iteration on the dependent joints phi_p, with the
//   actuated joints held, until every chain carries the platform to the same
//   pose as chain 1 (the residual of eq 15). Started from the current phi it
//   follows the assembly branch by continuity, also through a chain's full
//   extension. The Newton matrix is [df/dp] = -[A], HOCM's [A] of eq 27
//   (hocm_assemble) from the chain Jacobians.
// solve_chain_ik: each chain's inverse kinematics from a platform pose (Newton
//   on the chain's N joints from the mechanism file's seed).
// assemble: a closed configuration from the home pose or from actuated values.
#pragma once

#include "sim/forward_dynamics.hpp"

namespace loopsim {

struct ClosureResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // largest |f_i| at exit
};

template <int N>
double closure_residual_norm(const Model<N>& model, const Data<N>& d, Eigen::Matrix<double, Dims<N>::NP, 1>* f = nullptr) {
  (void)model;
  double worst = 0.0;
  for (int r = 1; r < N; ++r) {
    const Eigen::Matrix<double, N, 1> e = closure_residual<double, N>(d.frames[r], d.frames[0]);
    if (f) f->template segment<N>((r - 1) * N) = e;
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
  }
  return worst;
}

template <int N>
ClosureResult project_to_closure(const Model<N>& model, Data<N>& d, PhiVector<N>& phi, double tol = 1e-14,
                                 int max_iterations = 30) {
  using VecP = Eigen::Matrix<double, Dims<N>::NP, 1>;
  ClosureResult res;
  VecP f;
  double previous = 1e300;
  for (int it = 0; it <= max_iterations; ++it) {
    open_chain_positions(model, d, phi);
    res.residual = closure_residual_norm(model, d, &f);
    res.iterations = it;
    if (!(res.residual == res.residual)) return res;  // NaN
    if (res.residual <= tol) { res.converged = true; return res; }
    if (it > 3 && res.residual >= previous) {  // round-off floor reached
      res.converged = res.residual < 1e3 * tol;
      return res;
    }
    previous = res.residual;
    // Newton: [df/dp] dp = -f with [df/dp] = -[A] (HOCM's eq 27 matrix), so [A] dp = f
    hocm_assemble(d);
    d.luA.compute(d.A);
    VecP dp = f;
    d.luA.solve_in_place(dp);
    for (int r = 0; r < N; ++r)
      for (int j = 0; j < N; ++j)
        if (j != d.indep[r]) phi[model.phi_index(r, j)] += dp[d.passive_index(r, j)];
  }
  return res;
}

// Newton on one chain's joints so that it carries the platform to pose X.
template <int N>
ClosureResult solve_chain_ik(const ChainModel<N>& c, const Pose& X, Eigen::Matrix<double, N, 1>& q,
                             double tol = 1e-14, int max_iterations = 100) {
  ClosureResult res;
  ChainFrames<double, N> f, target;
  ChainMotion<double, N> m;
  Eigen::Matrix<double, N, N> J;
  target.R_P = X.R;
  target.o_P = X.p;
  for (int it = 0; it <= max_iterations; ++it) {
    chain_frames<double, N>(c, q, f);
    const Eigen::Matrix<double, N, 1> e = closure_residual<double, N>(f, target);
    res.residual = e.cwiseAbs().maxCoeff();
    res.iterations = it;
    if (!(res.residual == res.residual)) return res;
    if (res.residual <= tol) { res.converged = true; return res; }
    chain_jacobian(c, f, m, J);
    Eigen::Matrix<double, N, 1> dq = J.fullPivLu().solve(e);
    const double step = dq.cwiseAbs().maxCoeff();
    if (!(step == step)) return res;
    if (step > 0.3) dq *= 0.3 / step;  // damped far from the solution
    q -= dq;
  }
  res.converged = res.residual < 1e-12;
  return res;
}

}  // namespace loopsim
