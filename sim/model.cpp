#include "sim/model.hpp"

#include <algorithm>

namespace loopsim {

template <int N>
Model<N> build_model(const MechanismDesc& desc) {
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
    }
    c.R_end = cd.platform_frame.R;
    c.t_end = cd.platform_frame.p;
    c.attach_P = -(c.R_end.transpose() * c.t_end);
    c.actuated = cd.actuated_index();
    c.n_bodies = static_cast<int>(cd.bodies.size());
    c.n_massive = 0;
    for (int b = 0; b < c.n_bodies; ++b) {
      c.bodies[b].link = cd.bodies[b].link;
      c.bodies[b].mass = cd.bodies[b].mass;
      c.bodies[b].com = cd.bodies[b].com;
      c.bodies[b].inertia = cd.bodies[b].inertia;
      c.n_massive = std::max(c.n_massive, cd.bodies[b].link + 1);
    }
  }
  return m;
}

template Model<3> build_model<3>(const MechanismDesc&);
template Model<6> build_model<6>(const MechanismDesc&);

}  // namespace loopsim
