// rk45: the embedded Runge-Kutta pair of Dormand and Prince, 5(4), with step
// rejection and step-size control (Hairer, Norsett & Wanner, Solving ODEs I,
// II.4 and II.5), on the state y = (phi, phi_a_dot) of integrators.hpp.
//
// dopri5_advance integrates over one interval [0, T] (the simulator calls it
// for every dt, so it lands exactly on every control and output instant: the
// effort is constant over the interval) with as many accepted steps as the
// error estimate needs. The error of a step is the largest component of
// y5 - y4 over positions (m, rad) and rates (m/s, rad/s), held below `tol`
// (absolute). The first stage of a step is the last of the one before (FSAL);
// the first step of an interval evaluates it afresh, since the effort and,
// after a projection, the state change between intervals. A step must also
// pass the caller's check (the simulator's energy balance: near a type-2
// singularity of the mechanism the embedded estimate alone can be fooled by
// stages that straddle the singular spike of the accelerations).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "sim/step/integrators.hpp"

namespace loopsim {

// The stages of a step over states (P positions, V rates): fixed-size on the
// fast path (Dopri5Workspace<N>), dynamic on the general path (resize first).
template <class P, class V>
struct Dopri5States {
  P kp[7], phi_stage, phi_new;
  V kv[7], qd_stage, qd_new;
  double h = 0.0;  // the step to try next; carried from interval to interval
  // Stages are sums over all six slopes, the later ones with coefficient 0:
  // they must start finite (0 x NaN is NaN).
  Dopri5States() {
    for (auto& k : kp) k.setZero();
    for (auto& k : kv) k.setZero();
  }
  void resize(Eigen::Index np, Eigen::Index nv) {
    for (auto& k : kp) k.setZero(np);
    for (auto& k : kv) k.setZero(nv);
    phi_stage.setZero(np);
    phi_new.setZero(np);
    qd_stage.setZero(nv);
    qd_new.setZero(nv);
  }
};

template <int N>
struct Dopri5Workspace : Dopri5States<PhiVector<N>, JointVector<N>> {};

struct Dopri5Result {
  bool ok = true;         // false: the step size fell below h_min
  long accepted = 0, rejected = 0;
  double h_last = 0.0;    // the last step tried
  double err_last = 0.0;  // its error estimate / tol
  double t_fail = 0.0;    // offset in the interval where it gave up
};

// Deriv: void(const PhiVector&, const JointVector&, PhiVector& phid, JointVector& qdd)
// Check: double(const PhiVector& phi, const PhiVector& phi_new, const JointVector& qd_new), called right after
//   the evaluation at the new state: a further error of the step in units of tol (the simulator's energy
//   balance); Accept: bool(), called when a step is taken; true when it re-expressed the state (the
//   simulator's change of independent joints), which then needs a fresh first stage.
template <class P, class V, class Deriv, class Check, class Accept>
Dopri5Result dopri5_integrate(Dopri5States<P, V>& w, P& phi, V& qd, double T, double tol, Deriv&& f, Check&& check,
                              Accept&& accepted) {
  // Butcher tableau (Dormand & Prince 1980); e = b5 - b4.
  static constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  static constexpr double a21 = 1.0 / 5;
  static constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  static constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  static constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  static constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                          a65 = -5103.0 / 18656;
  static constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  static constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                          e6 = 22.0 / 525, e7 = -1.0 / 40;
  (void)c2, (void)c3, (void)c4, (void)c5;  // autonomous within an interval: the effort is held
  const double h_min = 1e-12 * T;
  const long max_steps = 1000000;

  Dopri5Result res;
  double t = 0.0;
  double h = w.h > 0.0 ? std::min(w.h, T) : T;
  bool last_rejected = false;
  f(phi, qd, w.kp[0], w.kv[0]);
  auto stage = [&](int k, double a1, double a2, double a3, double a4, double a5, double a6) {
    w.phi_stage = phi + h * (a1 * w.kp[0] + a2 * w.kp[1] + a3 * w.kp[2] + a4 * w.kp[3] + a5 * w.kp[4] + a6 * w.kp[5]);
    w.qd_stage = qd + h * (a1 * w.kv[0] + a2 * w.kv[1] + a3 * w.kv[2] + a4 * w.kv[3] + a5 * w.kv[4] + a6 * w.kv[5]);
    f(w.phi_stage, w.qd_stage, w.kp[k], w.kv[k]);
  };
  while (t < T) {
    // land exactly on T; avoid a sliver of a last step
    if (t + 1.01 * h >= T) h = T - t;
    stage(1, a21, 0, 0, 0, 0, 0);
    stage(2, a31, a32, 0, 0, 0, 0);
    stage(3, a41, a42, a43, 0, 0, 0);
    stage(4, a51, a52, a53, a54, 0, 0);
    stage(5, a61, a62, a63, a64, a65, 0);
    w.phi_new = phi + h * (b1 * w.kp[0] + b3 * w.kp[2] + b4 * w.kp[3] + b5 * w.kp[4] + b6 * w.kp[5]);
    w.qd_new = qd + h * (b1 * w.kv[0] + b3 * w.kv[2] + b4 * w.kv[3] + b5 * w.kv[4] + b6 * w.kv[5]);
    f(w.phi_new, w.qd_new, w.kp[6], w.kv[6]);
    const double err_phi = (h * (e1 * w.kp[0] + e3 * w.kp[2] + e4 * w.kp[3] + e5 * w.kp[4] + e6 * w.kp[5] +
                                 e7 * w.kp[6])).cwiseAbs().maxCoeff();
    const double err_qd = (h * (e1 * w.kv[0] + e3 * w.kv[2] + e4 * w.kv[3] + e5 * w.kv[4] + e6 * w.kv[5] +
                                e7 * w.kv[6])).cwiseAbs().maxCoeff();
    const double err = std::max(std::max(err_phi, err_qd) / tol, check(phi, w.phi_new, w.qd_new));
    res.h_last = h;
    res.err_last = err;
    if (err <= 1.0) {  // accept
      const bool landed = t + h >= T;
      t = landed ? T : t + h;
      phi = w.phi_new;
      qd = w.qd_new;
      w.kp[0] = w.kp[6];
      w.kv[0] = w.kv[6];
      if (accepted() && t < T) f(phi, qd, w.kp[0], w.kv[0]);  // re-expressed state: a fresh first stage
      ++res.accepted;
      const double grow = err > 0.0 ? 0.9 * std::pow(err, -0.2) : 5.0;
      const double h_next = h * std::clamp(grow, 0.2, last_rejected ? 1.0 : 5.0);
      // the interval's short last step says nothing about the next interval
      if (!landed || h_next < w.h || w.h == 0.0) w.h = h_next;
      h = h_next;
      last_rejected = false;
    } else {  // reject, shrink
      ++res.rejected;
      h *= std::clamp(0.9 * std::pow(err, -0.2), 0.1, 0.9);
      last_rejected = true;
      if (!(h >= h_min) || res.accepted + res.rejected > max_steps) {
        res.ok = false;
        res.t_fail = t;
        return res;
      }
    }
  }
  return res;
}

// The fast path's interval: states of N chains.
template <int N, class Deriv, class Check, class Accept>
Dopri5Result dopri5_advance(Dopri5Workspace<N>& w, PhiVector<N>& phi, JointVector<N>& qd, double T, double tol,
                            Deriv&& f, Check&& check, Accept&& accepted) {
  return dopri5_integrate(static_cast<Dopri5States<PhiVector<N>, JointVector<N>>&>(w), phi, qd, T, tol,
                          std::forward<Deriv>(f), std::forward<Check>(check), std::forward<Accept>(accepted));
}

}  // namespace loopsim
