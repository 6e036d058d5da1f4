// Time integration of the minimal-coordinate model (paper section 4.3).
//
// The state is y = (phi, phi_a_dot): all joint positions and the independent
// rates; the dependent rates are always phi_p_dot = [G_a^p](phi) phi_a_dot.
// f(y) = (phi_dot, phi_a_ddot) comes from forward_dynamics.
//   euler:            the paper's explicit scheme: phi_a_dot += phi_a_ddot dt,
//                     phi += phi_dot dt for all joints (no loop-closure solve,
//                     so the closure drifts unless projection is on).
//   symplectic-euler: phi_a_dot first, then phi += [G_a^phi] phi_a_dot_new dt.
//   heun:             Heun's second-order Runge-Kutta (explicit trapezoid):
//                     k1 = f(y), k2 = f(y + dt k1), y += dt (k1 + k2) / 2.
//   bs3:              Bogacki-Shampine third-order Runge-Kutta (its 3rd-order
//                     solution at a fixed step, without the embedded 2nd-order
//                     estimate): k1 = f(y), k2 = f(y + dt/2 k1),
//                     k3 = f(y + 3dt/4 k2), y += dt (2 k1 + 3 k2 + 4 k3) / 9.
//   rk4:              classical fourth-order Runge-Kutta on y.
//   rk45:             Dormand-Prince 5(4) with step-size control (dormand_prince.hpp).
// Deriv:  void(const PhiVector&, const JointVector&, PhiVector& phid, JointVector& qdd)
// Rates:  void(const JointVector& qd_a, PhiVector& phid), with the G of the last Deriv call
#pragma once

#include "sim/algorithm/forward_dynamics.hpp"
#include "sim/model/scene.hpp"

namespace loopsim {

template <int N>
struct IntegratorWorkspace {
  PhiVector<N> phid[4], phi_stage;
  JointVector<N> qdd[4], qd_stage;
};

template <int N, class Deriv, class Rates>
void integrate_step(Integrator kind, IntegratorWorkspace<N>& w, PhiVector<N>& phi, JointVector<N>& qd, double dt,
                    Deriv&& f, Rates&& rates) {
  switch (kind) {
    case Integrator::Euler:
      f(phi, qd, w.phid[0], w.qdd[0]);
      phi += dt * w.phid[0];
      qd += dt * w.qdd[0];
      break;
    case Integrator::SymplecticEuler:
      f(phi, qd, w.phid[0], w.qdd[0]);
      qd += dt * w.qdd[0];
      rates(qd, w.phid[0]);
      phi += dt * w.phid[0];
      break;
    case Integrator::Heun:
      f(phi, qd, w.phid[0], w.qdd[0]);
      w.phi_stage = phi + dt * w.phid[0];
      w.qd_stage = qd + dt * w.qdd[0];
      f(w.phi_stage, w.qd_stage, w.phid[1], w.qdd[1]);
      phi += (0.5 * dt) * (w.phid[0] + w.phid[1]);
      qd += (0.5 * dt) * (w.qdd[0] + w.qdd[1]);
      break;
    case Integrator::Bs3:
      f(phi, qd, w.phid[0], w.qdd[0]);
      w.phi_stage = phi + 0.5 * dt * w.phid[0];
      w.qd_stage = qd + 0.5 * dt * w.qdd[0];
      f(w.phi_stage, w.qd_stage, w.phid[1], w.qdd[1]);
      w.phi_stage = phi + 0.75 * dt * w.phid[1];
      w.qd_stage = qd + 0.75 * dt * w.qdd[1];
      f(w.phi_stage, w.qd_stage, w.phid[2], w.qdd[2]);
      phi += (dt / 9.0) * (2.0 * w.phid[0] + 3.0 * w.phid[1] + 4.0 * w.phid[2]);
      qd += (dt / 9.0) * (2.0 * w.qdd[0] + 3.0 * w.qdd[1] + 4.0 * w.qdd[2]);
      break;
    case Integrator::Rk4: {
      f(phi, qd, w.phid[0], w.qdd[0]);
      w.phi_stage = phi + 0.5 * dt * w.phid[0];
      w.qd_stage = qd + 0.5 * dt * w.qdd[0];
      f(w.phi_stage, w.qd_stage, w.phid[1], w.qdd[1]);
      w.phi_stage = phi + 0.5 * dt * w.phid[1];
      w.qd_stage = qd + 0.5 * dt * w.qdd[1];
      f(w.phi_stage, w.qd_stage, w.phid[2], w.qdd[2]);
      w.phi_stage = phi + dt * w.phid[2];
      w.qd_stage = qd + dt * w.qdd[2];
      f(w.phi_stage, w.qd_stage, w.phid[3], w.qdd[3]);
      phi += (dt / 6.0) * (w.phid[0] + 2.0 * w.phid[1] + 2.0 * w.phid[2] + w.phid[3]);
      qd += (dt / 6.0) * (w.qdd[0] + 2.0 * w.qdd[1] + 2.0 * w.qdd[2] + w.qdd[3]);
      break;
    }
    case Integrator::Rk45:  // error-controlled, over a whole interval: dormand_prince.hpp
      break;
  }
}

}  // namespace loopsim
