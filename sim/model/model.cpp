#include "sim/model/model.hpp"
#include "sim/model/scale.hpp"

#include <algorithm>
#include <cmath>

namespace loopsim {

template <int N>
Model<N> build_model(const MechanismDesc& desc, const PackKernels<N>* kernels) {
  Model<N> m;
  m.desc = &desc;
  m.home = desc.home;
  m.platform.mass = desc.platform.mass;
  m.platform.com = desc.platform.com;
  m.platform.inertia = desc.platform.inertia;
  for (int r = 0; r < N; ++r) {
    const ChainDesc& cd = desc.chains[r];
    ChainModel<N>& c = m.chains[r];
    for (int j = 0; j < N; ++j) {
      c.joints[j].type = cd.joints[j].type;
      c.joints[j].R0 = cd.joints[j].origin.R;
      c.joints[j].t0 = cd.joints[j].origin.p;
      c.joints[j].axis = cd.joints[j].axis;
      JointModel& jm = c.joints[j];
      jm.R0_identity = jm.R0 == Eigen::Matrix3d::Identity();
      jm.t0_zero = jm.t0.isZero(0.0);
      jm.t0_axis = -1;
      for (int a = 0; a < 3; ++a)
        if (jm.t0[a] != 0.0 && jm.t0[(a + 1) % 3] == 0.0 && jm.t0[(a + 2) % 3] == 0.0) jm.t0_axis = a;
      if (!jm.R0_identity) {
        bool perm = true;
        for (int k = 0; k < 3 && perm; ++k) {
          int nonzero = 0;
          for (int i = 0; i < 3; ++i) {
            const double v = jm.R0(i, k);
            if (v == 0.0) continue;
            if (std::abs(v) != 1.0) perm = false;
            jm.R0_column[k] = i;
            jm.R0_sign[k] = v > 0 ? 1.0 : -1.0;
            ++nonzero;
          }
          perm = perm && nonzero == 1;
        }
        jm.R0_permutation = perm;
      }
      // +-e_a only when the axis is exactly that: (1e-8, 0, 1) is no coordinate axis
      jm.axis_index = -1;
      for (int a = 0; a < 3; ++a)
        if (std::abs(jm.axis[a]) == 1.0 && jm.axis[(a + 1) % 3] == 0.0 && jm.axis[(a + 2) % 3] == 0.0) {
          jm.axis_index = a;
          jm.axis_sign = jm.axis[a] > 0 ? 1.0 : -1.0;
        }
    }
    // Spherical joint: three revolutes, the last two without offset (their
    // axes pass through the first one's origin). The three axes must span
    // space for the block inverse; that is checked where it is used (a zero
    // determinant there is a singular chain, as it is for the LU).
    if (m.task == TaskSpace::Spatial)
      for (int j = 0; j + 2 < N && c.wrist < 0; ++j)
        if (c.joints[j].type == JointType::Revolute && c.joints[j + 1].type == JointType::Revolute &&
            c.joints[j + 2].type == JointType::Revolute && c.joints[j + 1].t0_zero && c.joints[j + 2].t0_zero)
          c.wrist = j;
    c.R_end = cd.platform_frame.R;
    c.t_end = cd.platform_frame.p;
    c.R_end_identity = c.R_end == Eigen::Matrix3d::Identity();
    c.attach_P = -(c.R_end.transpose() * c.t_end);
    c.actuated = cd.actuated_index();
    c.n_bodies = static_cast<int>(cd.bodies.size());
    c.n_massive = 0;
    for (int b = 0; b < c.n_bodies; ++b) {
      c.bodies[b].link = cd.bodies[b].link;
      c.bodies[b].mass = cd.bodies[b].mass;
      c.bodies[b].com = cd.bodies[b].com;
      c.bodies[b].inertia = cd.bodies[b].inertia;
      c.bodies[b].inertia_diagonal = c.bodies[b].inertia.isDiagonal(0.0);
      c.n_massive = std::max(c.n_massive, cd.bodies[b].link + 1);
    }
  }
  m.length = mechanism_length(m);
  if (kernels && kernels->prepare(m)) m.pack = kernels;
  return m;
}

template Model<3> build_model<3>(const MechanismDesc&, const PackKernels<3>*);
template Model<6> build_model<6>(const MechanismDesc&, const PackKernels<6>*);

}  // namespace loopsim
