// Per-evaluation workspace, built once from a Model<N> and reused every step:
// nothing in it is allocated on the heap. Fields are grouped by the pipeline
// stage that writes them (forward_dynamics.hpp):
//   1 positions -> 2 first-order loop constraints -> 3 dependent rates ->
//   4 velocities -> 5 second-order loop constraints -> 6 open-chain dynamics ->
//   7 closed-chain dynamics.
#pragma once

#include <array>

#include <Eigen/Cholesky>

#include "sim/math/small_lu.hpp"
#include "sim/model/chain_state.hpp"
#include "sim/model/model.hpp"
#include "sim/model/solver.hpp"

namespace loopsim {


template <int N, class S = double>
struct Data {
  using D = Dims<N>;
  using MatN = Eigen::Matrix<S, N, N>;
  using VecN = Eigen::Matrix<S, N, 1>;
  using MatP = Eigen::Matrix<S, D::NP, D::NP>;
  using MatPN = Eigen::Matrix<S, D::NP, N>;
  using VecP = Eigen::Matrix<S, D::NP, 1>;
  using VecPhi = Eigen::Matrix<S, D::NPHI, 1>;

  // The partition of phi into independent joints phi_a (one per chain, the
  // paper's generalized coordinates) and dependent joints phi_p. By default
  // the actuated joints; Simulator may switch it away from a singularity of
  // that choice (generalized coordinate partitioning).
  std::array<int, N> indep;
  // Index of joint j of chain r in phi_p (chain-major, the independent joint skipped).
  int passive_index(int r, int j) const { return r * (N - 1) + (j < indep[r] ? j : j - 1); }

  // 1. positions: sin and cos of every joint angle, frames, motion subspaces
  //    and [rG_phi^u] of every chain (eq 2)
  std::array<double, D::NPHI> sin_phi, cos_phi;
  std::array<ChainFrames<S, N>, N> frames;
  std::array<ChainMotion<S, N>, N> motion;
  std::array<MatN, N> J;
  // 2. first-order loop constraints: phi_p_dot = G_ap phi_a_dot (eqs 19, 29, 42);
  //    u_dot = G_au phi_a_dot (eqs 41, 53)
  MatPN G_ap;
  MatN G_au;
  // 3. all joint rates phi_dot = [G_a^phi] phi_a_dot (eq 48), chain-major
  VecPhi phid;
  // 4. velocity products H(r_phi, r_phi_dot) (eq 3)
  std::array<VecN, N> H;
  // 5. second-order loop constraints: (Gdot_a^p phi_a_dot) (eqs 20, 33, 46), H_a (eqs 41, 55)
  VecP Gd_p;
  VecN H_a;

  // scratch of the loop-constraint methods
  MatP A;                                  // HOCM [A], or PCDM [df/dp]
  MatPN B;                                 // HOCM [B], or PCDM -[df/da]
  SmallLU<S, D::NP> luA;
  std::array<MatN, N> Jinv;                // ICTM [rG_u^phi] (eq 34)
  SmallLU<S, N> luN;
  MatN G_ua;                               // ICTM [G_u^a] (eq 37)
  MatPN G_up;                              // ICTM [G_u^p] (eq 37)
  VecN V_a;                                // ICTM V_a, V_p (eq 38)
  VecP V_p;

  // conditioning of the inversions of the last evaluation (reciprocal 1-norm
  // condition estimates) and the ICTM fallback bookkeeping
  double rcond_chain_min = 1.0;  // worst chain Jacobian (ICTM per-chain inversion)
  double rcond_mech = 1.0;       // [A] (HOCM/PCDM) or [G_u^a] (ICTM)
  bool fell_back = false;        // this evaluation's ICTM fell back to HOCM
  long fallbacks = 0;            // ICTM evaluations that fell back, running count
  long evaluations = 0;

  // 6. open-chain dynamics per chain (eq 4) and the platform in u
  std::array<Eigen::Matrix<double, N, N>, N> M;  // [rI*_phiphi]
  std::array<Eigen::Matrix<double, N, 1>, N> C;  // C(r_phi, r_phi_dot), gravity included
  Eigen::Matrix<double, N, N> M_u;               // platform inertia in u
  Eigen::Matrix<double, N, 1> C_u;               // platform bias force in u
  // 7. closed-chain dynamics (eqs 10-14)
  Eigen::Matrix<double, N, N> I_aa;
  Eigen::Matrix<double, N, 1> C_a;
  Eigen::Matrix<double, N, 1> qdd_a;

  // The last evaluation (or closure projection) ran on the chain pack
  // (chain_pack.hpp, Model::pack): then frames (but for every chain's R_P and
  // o_P), motion, J and Jinv above were not written; open_chain_positions
  // clears it. body_com is written by a packed evaluation's dynamics
  // (body_com_fresh; a projection after it makes it stale).
  bool packed = false;
  bool body_com_fresh = false;
  std::array<std::array<Eigen::Matrix<double, 3, 1>, N>, N> body_com;  // chain r's bodies, world
  alignas(64) PackStateStorage<N> pack_state;  // the kernels' lanes

  explicit Data(const Model<N>& model) {
    for (int r = 0; r < N; ++r) indep[r] = model.chains[r].actuated;
    G_ap.setZero(); G_au.setZero(); phid.setZero(); Gd_p.setZero(); H_a.setZero();
    A.setZero(); B.setZero();
    for (int r = 0; r < N; ++r) { M[r].setZero(); C[r].setZero(); }
  }
};

}  // namespace loopsim
