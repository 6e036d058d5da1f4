// The immutable, fixed-size model of a fully parallel mechanism with N chains
// of N joints each (N = N_L = N_j = N_o = N_a; N_p = N (N - 1)).
// Built once from a MechanismDesc; every algorithm takes it by const reference.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "sim/model/chain_kernels.hpp"
#include "sim/model/mechanism.hpp"

namespace loopsim {

template <int N>
struct Dims {
  static constexpr int NJ = N;            // joints per chain
  static constexpr int NL = N;            // chains
  static constexpr int NO = N;            // task-space dimension of u
  static constexpr int NA = N;            // actuated (independent) joints
  static constexpr int NP = N * (N - 1);  // passive (dependent) joints
  static constexpr int NPHI = N * N;      // all joints, chain-major
};

struct JointModel {
  JointType type = JointType::Revolute;
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();  // parent link -> joint frame rotation
  Eigen::Vector3d t0 = Eigen::Vector3d::Zero();      // parent link -> joint frame offset
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit axis in the joint frame
  // derived, for the fast paths of chain_frames: each set only where the data
  // is exactly of its form (a shortcut's products with 0 and +-1 are then exact)
  bool R0_identity = true;
  // R0 a signed permutation other than the identity: column k of R0 is
  // R0_sign[k] e_{R0_column[k]}, so R R0 permutes and negates R's columns
  bool R0_permutation = false;
  std::array<int, 3> R0_column{0, 1, 2};
  std::array<double, 3> R0_sign{1.0, 1.0, 1.0};
  bool t0_zero = true;
  int t0_axis = -1;  // t0 along e_{t0_axis} only (R t0 is one column scaled), or -1
  int axis_index = 2;      // the axis is exactly +-e_{axis_index}, or -1 for a general axis
  double axis_sign = 1.0;
};

struct BodyModel {
  int link = 0;        // carried by the child link of this joint
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, link frame
  bool inertia_diagonal = false;  // principal axes along the link frame's (derived)
};

template <int N>
struct ChainModel {
  std::array<JointModel, N> joints;
  Eigen::Matrix3d R_end = Eigen::Matrix3d::Identity();  // last link -> platform frame
  Eigen::Vector3d t_end = Eigen::Vector3d::Zero();
  bool R_end_identity = true;  // derived: the platform frame turns nothing
  Eigen::Vector3d attach_P = Eigen::Vector3d::Zero();   // last link origin in the platform frame
  std::array<BodyModel, N> bodies{};
  int n_bodies = 0;
  int n_massive = 0;   // joints 0..n_massive-1 carry mass; the rest of rI*, rC is zero
  int actuated = 0;    // index k_r of the actuated joint in the chain
  // First of three consecutive revolute joints whose axes meet at one point
  // (a spherical joint: the second and third joint frames have no offset, so
  // all three axes pass through the first one's origin), or -1. Spatial
  // mechanisms only; chain_inverse.hpp then inverts [rG_phi^u] by 3 x 3 blocks.
  int wrist = -1;
};

template <int N>
struct Model {
  using D = Dims<N>;
  TaskSpace task = N == 3 ? TaskSpace::Planar : TaskSpace::Spatial;
  std::array<ChainModel<N>, N> chains;
  BodyModel platform;  // link unused; com/inertia in the platform frame
  Pose home;
  // The mechanism's own length scale in m (scale.hpp: mechanism_length); its
  // thresholds count lengths in units of it.
  double length = 1.0;
  const MechanismDesc* desc = nullptr;  // names, for output only
  // The chains side by side in SIMD lanes (chain_kernels.hpp), or nullptr: one
  // chain at a time. pack_model holds the kernels' lane parameters.
  const PackKernels<N>* pack = nullptr;
  alignas(64) PackModelStorage<N> pack_model;

  // Rows of the 6-D classical twist (v, w) that form u_dot: planar (vx, vy, wz).
  static constexpr std::array<int, N> task_rows() {
    if constexpr (N == 3) return {0, 1, 5};
    else return {0, 1, 2, 3, 4, 5};
  }
  static constexpr int phi_index(int r, int j) { return r * N + j; }
};

// kernels: a chain pack's (sim/pack/chain_pack.hpp: pack_kernels), kept if
// the chains are alike; nullptr: one chain at a time.
template <int N>
Model<N> build_model(const MechanismDesc& desc, const PackKernels<N>* kernels = nullptr);

}  // namespace loopsim
