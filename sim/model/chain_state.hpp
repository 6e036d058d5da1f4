// What the open-chain kinematics (sim/algorithm/chain_kinematics.hpp) keep of
// one chain per evaluation, in Data: its frames and its motion. Generic in
// the scalar (double, dual numbers for PCDM, SIMD lanes, a counting scalar).
#pragma once

#include <array>

#include "sim/math/spatial.hpp"

namespace loopsim {

// World poses along one chain at joint coordinates q.
template <class S, int N>
struct ChainFrames {
  std::array<Mat3<S>, N> R;     // link j orientation (after joint j)
  std::array<Vec3<S>, N> p;     // link j origin (on joint j's axis for a revolute)
  std::array<Vec3<S>, N> axis;  // joint j axis, world
  Mat3<S> R_P;                  // platform orientation as carried by this chain
  Vec3<S> o_P;                  // platform origin as carried by this chain
};

// Velocity-level state of one chain: joint motions S_j, link velocities V_j and
// velocity-product (bias) accelerations A_j of every link, all spatial, world.
template <class S, int N>
struct ChainMotion {
  std::array<Vec6<S>, N> Sj;
  std::array<Vec6<S>, N> V;
  std::array<Vec6<S>, N> A;  // link acceleration at r_phi_ddot = 0, no gravity
};

}  // namespace loopsim
