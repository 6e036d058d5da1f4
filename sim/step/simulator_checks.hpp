// The checks after every step of Simulator<N> (simulator.hpp, which lists
// them): divergence, the energy defect of a step, the energy balance of the
// run and the joint ranges; each fails the run, warns or is ignored as the
// scene says. Included at the end of simulator.hpp.
#pragma once

#include <cmath>
#include <cstdio>

#include "sim/step/simulator.hpp"

namespace loopsim {

template <int N>
void Simulator<N>::check_divergence() {
  if (!phi_.allFinite() || !qd_.allFinite()) fail("diverged: the state is not finite");
  const double rate = qd_.cwiseAbs().maxCoeff();
  if (rate > kMaxRate) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "diverged: a joint rate reached %.3g (rad/s or m/s; bound %.0e)", rate, kMaxRate);
    fail(buf);
  }
}

// Called at the start of step k+1 with E(t_k+1), for the step k -> k+1.
template <int N>
void Simulator<N>::check_defect(double e_now, double ke_now) {
  if (defect_checked_ == steps_) return;  // observe() checked this state already
  defect_checked_ = steps_;
  ke_peak_ = std::max(ke_peak_, ke_now);
  if (have_prev_) {
    const double defect = e_now - e_prev_ - w_prev_;
    const double scale = ke_peak_ + std::abs(w_prev_);
    const double rel = relative(defect, roundoff(e_now) + roundoff(e_prev_), scale);
    if (!(rel <= defect_worst_)) defect_worst_ = rel;
    const double limit = scene_.solver.defect_max + start_allowance();
    if (!(rel <= limit) && scene_.solver.on_defect != Policy::Ignore) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "energy defect: the step from t = %.6f s changed the energy by %.4g J against %.4g J of work "
                    "(defect %.3g J, %.3g of the motion's energy %.3g J; limit %.3g); %s",
                    stage_time_ - scene_.solver.dt, e_now - e_prev_, w_prev_, defect, rel, scale,
                    limit, conditioning().c_str());
      if (scene_.solver.on_defect == Policy::Stop) fail(buf);
      if (warnings_.defect_steps++ == 0) warnings_.first_defect = at_time(buf);
    }
    check_balance(e_now);
  }
  e_prev_ = e_now;
  ke_prev_ = ke_now;
  have_prev_ = true;
}

// The run's balance E(t_k) - E(0) - W(0, t_k) at the state of step steps_.
template <int N>
void Simulator<N>::check_balance(double e_now) {
  if (balance_checked_ == steps_) return;
  balance_checked_ = steps_;
  const double balance = e_now - e0_ - work_;
  const double scale = ke_peak_ + work_abs_;
  const double rel = relative(balance, roundoff(e_now) + roundoff(e0_) + roundoff(work_abs_), scale);
  if (!(rel <= balance_worst_)) balance_worst_ = rel;
  const double limit = balance_limit(scene_.solver, model_.length) + start_allowance();
  if (!(rel <= limit) && scene_.solver.on_defect != Policy::Ignore) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "energy balance: since t = 0 the energy changed by %.4g J against %.4g J of work (balance error "
                  "%.3g J, %.3g of the motion's energy %.3g J; limit %.3g for %s, solver.balance_max); %s",
                  e_now - e0_, work_, balance, rel, scale, limit, integrator_name(scene_.solver.integrator),
                  conditioning().c_str());
    if (scene_.solver.on_defect == Policy::Stop) fail(buf);
    if (warnings_.balance_steps++ == 0) warnings_.first_balance = at_time(buf);
  }
}

template <int N>
void Simulator<N>::check_limits() {
  if (scene_.limits == Policy::Ignore) return;
  const MechanismDesc& md = scene_.mechanism;
  for (int r = 0; r < N; ++r)
    for (int j = 0; j < N; ++j) {
      const JointDesc& jd = md.chains[r].joints[j];
      const double q = phi_[Model<N>::phi_index(r, j)];
      if (!jd.limits_motion || (q >= jd.lower && q <= jd.upper)) continue;
      char buf[256];
      std::snprintf(buf, sizeof buf, "joint '%s.%s' left its range: %.6g %s, range [%.6g, %.6g] (scene \"limits\": %s)",
                    md.chains[r].name.c_str(), jd.name.c_str(), q, jd.type == JointType::Prismatic ? "m" : "rad",
                    jd.lower, jd.upper, policy_name(scene_.limits));
      if (scene_.limits == Policy::Stop) fail(buf);
      if (warnings_.limit_steps++ == 0) {
        warnings_.first_limit = at_time(buf);
      }
      return;
    }
}

}  // namespace loopsim
