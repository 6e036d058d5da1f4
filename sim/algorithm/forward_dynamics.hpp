// The evaluation pipeline of one state (paper section 4.3, steps 1-3):
//   open-chain kinematics -> loop constraints (G, Gdot qdot) -> open-chain
//   dynamics -> closed-chain dynamics -> phi_a_ddot = I_aa^-1 (T_a - C_a).
// Each stage writes named fields of Data (data.hpp).
#pragma once

#include "sim/algorithm/chain_dynamics.hpp"
#include "sim/algorithm/closed_chain_dynamics.hpp"
#include "sim/algorithm/ictm.hpp"
#include "sim/algorithm/pcdm.hpp"
#include "sim/algorithm/platform_wrench.hpp"

namespace loopsim {

struct ConstraintSettings {
  Method method = Method::Ictm;
  double ictm_rcond_min = 1e-6;   // below: ICTM falls back to HOCM for that evaluation
  double singular_rcond_min = 1e-10;  // below: the mechanism itself is singular
};

template <int N> using PhiVector = Eigen::Matrix<double, Dims<N>::NPHI, 1>;
template <int N> using JointVector = Eigen::Matrix<double, N, 1>;

// Stage 1: frames and [rG_phi^u] of every chain at phi.
template <int N>
void open_chain_positions(const Model<N>& model, Data<N>& d, const PhiVector<N>& phi) {
  d.packed = false;
  d.body_com_fresh = false;
  sin_cos_all<Dims<N>::NPHI>(phi.data(), d.sin_phi.data(), d.cos_phi.data());  // prismatic ones unused
  for (int r = 0; r < N; ++r) {
    const JointTrig trig{d.sin_phi.data() + r * N, d.cos_phi.data() + r * N};
    chain_frames<double, N>(model.chains[r], phi.template segment<N>(r * N), d.frames[r], trig);
    chain_jacobian(model.chains[r], d.frames[r], d.motion[r], d.J[r]);
  }
}

// Stage 2.
template <int N>
void loop_constraints_first_order(const Model<N>& model, Data<N>& d, const ConstraintSettings& s,
                                  const PhiVector<N>& phi) {
  switch (s.method) {
    case Method::Pcdm: pcdm_first_order(model, d, phi); break;
    case Method::Hocm: hocm_first_order(model, d); break;
    case Method::Ictm: ictm_first_order(model, d, s.ictm_rcond_min); break;
  }
  ++d.evaluations;
}

// Stage 3: phi_dot = [G_a^phi] phi_a_dot (eq 48).
template <int N>
void dependent_rates(const Model<N>& model, Data<N>& d, const JointVector<N>& qd_a) {
  const Eigen::Matrix<double, Dims<N>::NP, 1> qd_p = d.G_ap.lazyProduct(qd_a);
  for (int r = 0; r < N; ++r)
    for (int j = 0; j < N; ++j)
      d.phid[model.phi_index(r, j)] = j == d.indep[r] ? qd_a[r] : qd_p[d.passive_index(r, j)];
}

// Stage 4: link velocities and H of every chain.
template <int N>
void open_chain_velocities(const Model<N>& model, Data<N>& d) {
  (void)model;
  for (int r = 0; r < N; ++r)
    chain_velocity(d.frames[r], d.phid.template segment<N>(r * N), d.motion[r], d.H[r]);
}

// Stage 5.
template <int N>
void loop_constraints_second_order(const Model<N>& model, Data<N>& d, const ConstraintSettings& s,
                                   const PhiVector<N>& phi) {
  switch (s.method) {
    case Method::Pcdm: pcdm_second_order(model, d, phi); break;
    case Method::Hocm: hocm_second_order(model, d); break;
    case Method::Ictm: ictm_second_order(model, d); break;
  }
}

// Stages 1-5: everything kinematic at (phi, phi_a_dot).
template <int N>
void kinematics(const Model<N>& model, Data<N>& d, const ConstraintSettings& s, const PhiVector<N>& phi,
                const JointVector<N>& qd_a) {
  open_chain_positions(model, d, phi);
  loop_constraints_first_order(model, d, s, phi);
  dependent_rates(model, d, qd_a);
  open_chain_velocities(model, d);
  loop_constraints_second_order(model, d, s, phi);
}

// Stages 6-7: [I_aa] and C_a (needs kinematics()).
template <int N>
void dynamics_terms(const Model<N>& model, Data<N>& d, const Eigen::Vector3d& gravity, const JointVector<N>& qd_a) {
  for (int r = 0; r < N; ++r)
    chain_dynamics(model.chains[r], d.frames[r], d.motion[r], gravity, d.M[r], d.C[r]);
  const Eigen::Matrix<double, N, 1> ud = d.G_au * qd_a;
  platform_dynamics(model.platform, d.frames[0], ud, gravity, d.M_u, d.C_u);
  closed_chain_dynamics(model, d);
}

// Stages 1-7 for ICTM with the chains side by side in SIMD lanes (Model::pack,
// chain_pack.hpp): per chain the same operations as the stages above; at
// the mechanism level (eqs 41, 45, 46, 13-14) the same code, or kernels that
// give its bits (a row per register) where the pack has them. Returns
// false, with nothing usable written, when a chain Jacobian is too badly
// conditioned for ICTM: the caller then runs the stages one chain at a time,
// which falls back to HOCM and counts it.
template <int N>
bool packed_terms(const Model<N>& model, Data<N>& d, const ConstraintSettings& s, const Eigen::Vector3d& gravity,
                  const PhiVector<N>& phi, const JointVector<N>& qd_a) {
  const double rc = model.pack->first_order(model, d, phi.data());  // stages 1-2 per chain
  if (!(rc >= s.ictm_rcond_min)) return false;
  d.packed = true;
  d.body_com_fresh = false;
  d.fell_back = false;
  d.rcond_chain_min = rc;
  if (model.pack->first_order_mechanism) model.pack->first_order_mechanism(d);
  else ictm_first_order_mechanism(d);
  ++d.evaluations;
  dependent_rates(model, d, qd_a);
  model.pack->second_order(model, d);  // stages 4-5 per chain
  ictm_second_order_mechanism(d);
  model.pack->dynamics(model, d, gravity.data());  // stage 6 per chain
  d.body_com_fresh = true;
  const Eigen::Matrix<double, N, 1> ud = d.G_au * qd_a;
  platform_dynamics(model.platform, d.frames[0], ud, gravity, d.M_u, d.C_u);
  if (model.pack->closed_chain) {
    closed_chain_platform_terms(d);
    model.pack->closed_chain(model, d);
  } else {
    closed_chain_dynamics(model, d);
  }
  return true;
}

// Stages 1-7, on the chain pack where the model has one and the method is ICTM.
template <int N>
void evaluation_terms(const Model<N>& model, Data<N>& d, const ConstraintSettings& s, const Eigen::Vector3d& gravity,
                      const PhiVector<N>& phi, const JointVector<N>& qd_a) {
  if (model.pack && s.method == Method::Ictm && packed_terms(model, d, s, gravity, phi, qd_a)) return;
  kinematics(model, d, s, phi, qd_a);
  dynamics_terms(model, d, gravity, qd_a);
}

// Generalized forces on the independent coordinates from the actuator
// efforts, by virtual work: T_a = sum_r tau_r (row of [G_a^phi] of chain r's
// actuated joint)^T. With the default partition (independent = actuated)
// this is T_a = tau.
template <int N>
JointVector<N> independent_forces(const Model<N>& model, const Data<N>& d, const JointVector<N>& tau) {
  JointVector<N> T = JointVector<N>::Zero();
  for (int r = 0; r < N; ++r) {
    const int k = model.chains[r].actuated;
    if (k == d.indep[r]) T[r] += tau[r];
    else T.noalias() += tau[r] * d.G_ap.row(d.passive_index(r, k)).transpose();
  }
  return T;
}

// The actuator efforts whose generalized forces are T (independent_forces
// solved for tau). False where the actuated joints cannot produce every T_a
// at this state (the partition's rows of [G_a^phi] at the actuated joints
// are singular, reciprocal condition below rcond_min).
template <int N>
bool actuator_efforts(const Model<N>& model, const Data<N>& d, const JointVector<N>& T, JointVector<N>& tau,
                      double rcond_min = 1e-10) {
  Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Zero();  // T = A tau
  for (int r = 0; r < N; ++r) {
    const int k = model.chains[r].actuated;
    if (k == d.indep[r]) A(r, r) = 1.0;
    else A.col(r) = d.G_ap.row(d.passive_index(r, k)).transpose();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> lu(A);
  if (!(lu.rcond() >= rcond_min)) return false;
  tau = lu.solve(T);
  return tau.allFinite();
}

// Forward dynamics: phi_a_ddot = [I_aa]^-1 (T_a - C_a) (section 4.3), with tau
// the actuator efforts and, optionally, an external wrench on the platform
// (platform_wrench.hpp) added to T_a. Result in d.qdd_a.
template <int N>
void forward_dynamics(const Model<N>& model, Data<N>& d, const ConstraintSettings& s, const Eigen::Vector3d& gravity,
                      const PhiVector<N>& phi, const JointVector<N>& qd_a, const JointVector<N>& tau,
                      const PlatformWrench* wrench = nullptr) {
  evaluation_terms(model, d, s, gravity, phi, qd_a);
  JointVector<N> T = independent_forces(model, d, tau);
  if (wrench && wrench->active()) T += wrench_forces(d, *wrench);
  const JointVector<N> rhs = T - d.C_a;
  cholesky_solve<N>(d.I_aa, rhs, d.qdd_a);
}

// Inverse dynamics: T_a = [I_aa] phi_a_ddot + C_a (eqs 9-10), less the
// external wrench's share when one acts.
template <int N>
JointVector<N> inverse_dynamics(const Model<N>& model, Data<N>& d, const ConstraintSettings& s,
                                const Eigen::Vector3d& gravity, const PhiVector<N>& phi, const JointVector<N>& qd_a,
                                const JointVector<N>& qdd_a, const PlatformWrench* wrench = nullptr) {
  evaluation_terms(model, d, s, gravity, phi, qd_a);
  JointVector<N> T = d.I_aa * qdd_a + d.C_a;
  if (wrench && wrench->active()) T -= wrench_forces(d, *wrench);
  return T;
}

}  // namespace loopsim
