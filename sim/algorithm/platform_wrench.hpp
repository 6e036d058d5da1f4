// An external wrench on the platform, a general input of the forward
// dynamics (a perturbation, a contact, a payload's pull): a force fixed in the
// world, applied at a point fixed in the platform. It enters by virtual work
// through the external kinematics (eqs 52-55): with u_dot the twist (v_o, w)
// of the platform origin, F_u = (f, r x f), r the point from the origin, and
// the generalized force on the independent coordinates is [G_a^u]^T F_u.
// Its work over a step is f . (x(t_k+1) - x(t_k)), x the point in the world.
#pragma once

#include "sim/model/data.hpp"

namespace loopsim {

struct PlatformWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // world frame, N
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // platform frame, m
  bool active() const { return force.squaredNorm() > 0.0; }
};

// The point of application in the world (needs the frames of chain 1).
template <int N>
Eigen::Vector3d wrench_point(const Data<N>& d, const PlatformWrench& w) {
  return d.frames[0].o_P + d.frames[0].R_P * w.point;
}

// [G_a^u]^T F_u (needs the first-order loop constraints at the state).
template <int N>
Eigen::Matrix<double, N, 1> wrench_forces(const Data<N>& d, const PlatformWrench& w) {
  const Eigen::Vector3d r = d.frames[0].R_P * w.point;
  Eigen::Matrix<double, 6, 1> F6;
  F6 << w.force, r.cross(w.force);
  constexpr auto rows = Model<N>::task_rows();
  Eigen::Matrix<double, N, 1> Fu;
  for (int i = 0; i < N; ++i) Fu[i] = F6[rows[i]];
  return d.G_au.transpose() * Fu;
}

}  // namespace loopsim
