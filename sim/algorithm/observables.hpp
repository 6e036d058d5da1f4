// What a snapshot reports about a state: every body's pose and velocity,
// the joint axes (for drawing), loop-closure residuals at the cut joints, and
// the total energy. Needs kinematics() at the state.
#pragma once

#include <cmath>
#include <stdexcept>

#include "sim/model/data.hpp"
#include "sim/model/snapshot.hpp"

namespace loopsim {

inline double body_energy(double m, const Eigen::Matrix3d& Ic_world, const Eigen::Vector3d& x,
                          const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& gravity) {
  return 0.5 * m * v.squaredNorm() + 0.5 * w.dot(Ic_world * w) - m * gravity.dot(x);
}

// Potential energy -sum m g.x of the platform and every body (needs
// open_chain_positions, or an evaluation on the chain pack: Data::packed).
template <int N>
double potential_energy(const Model<N>& model, const Data<N>& d, const Eigen::Vector3d& gravity) {
  if (d.packed && !d.body_com_fresh)
    throw std::logic_error("potential_energy: no body positions since the last loop-closure projection");
  const ChainFrames<double, N>& f0 = d.frames[0];
  double v = -model.platform.mass * gravity.dot(f0.o_P + f0.R_P * model.platform.com);
  for (int r = 0; r < N; ++r)
    for (int bi = 0; bi < model.chains[r].n_bodies; ++bi) {
      const BodyModel& bm = model.chains[r].bodies[bi];
      const Eigen::Vector3d x =
          d.packed ? d.body_com[r][bi] : Eigen::Vector3d(d.frames[r].p[bm.link] + d.frames[r].R[bm.link] * bm.com);
      v -= bm.mass * gravity.dot(x);
    }
  return v;
}

template <int N>
void fill_observables(const Model<N>& model, const Data<N>& d, const Eigen::Vector3d& gravity, Snapshot& s) {
  int n_bodies = 1;
  for (const auto& c : model.chains) n_bodies += c.n_bodies;
  s.bodies.resize(n_bodies);
  s.joints.resize(N * N);
  s.chain_ends.resize(N);
  double energy = 0.0;
  // platform, carried by chain 1 (index 0): its last link's velocity
  {
    const ChainFrames<double, N>& f = d.frames[0];
    const Vec6<double>& V = d.motion[0].V[N - 1];
    BodyState& b = s.bodies[0];
    b.x = f.o_P + f.R_P * model.platform.com;
    b.w = V.head<3>();
    b.v = V.tail<3>() + b.w.cross(b.x);
    b.q = Eigen::Quaterniond(f.R_P);
    energy += body_energy(model.platform.mass, f.R_P * model.platform.inertia * f.R_P.transpose(), b.x, b.v, b.w,
                          gravity);
  }
  int k = 1;
  double gap = 0.0, gap_rot = 0.0, gap_vel = 0.0;
  const Vec6<double>& VP = d.motion[0].V[N - 1];
  for (int r = 0; r < N; ++r) {
    const ChainModel<N>& c = model.chains[r];
    const ChainFrames<double, N>& f = d.frames[r];
    for (int bi = 0; bi < c.n_bodies; ++bi) {
      const BodyModel& bm = c.bodies[bi];
      const Vec6<double>& V = d.motion[r].V[bm.link];
      BodyState& b = s.bodies[k++];
      b.x = f.p[bm.link] + f.R[bm.link] * bm.com;
      b.w = V.head<3>();
      b.v = V.tail<3>() + b.w.cross(b.x);
      b.q = Eigen::Quaterniond(f.R[bm.link]);
      energy += body_energy(bm.mass, f.R[bm.link] * bm.inertia * f.R[bm.link].transpose(), b.x, b.v, b.w, gravity);
    }
    for (int j = 0; j < N; ++j) {
      JointState& js = s.joints[r * N + j];
      js.type = c.joints[j].type;
      js.actuated = j == c.actuated;
      js.axis = f.axis[j];
      js.p = f.p[j];  // link origin: on the axis of a revolute, the slider's end for a prismatic
    }
    // cut joint r: where chain r ends vs where the platform (chain 1) has that point
    const Eigen::Vector3d end_r = f.p[N - 1];
    const Eigen::Vector3d end_0 = d.frames[0].o_P + d.frames[0].R_P * c.attach_P;
    s.chain_ends[r] = end_r;
    gap = std::max(gap, (end_r - end_0).norm());
    const Eigen::AngleAxisd err(f.R_P * d.frames[0].R_P.transpose());
    gap_rot = std::max(gap_rot, std::abs(err.angle()));
    const Vec6<double>& Vr = d.motion[r].V[N - 1];
    const Eigen::Vector3d v_r = Vr.tail<3>() + Vr.head<3>().cross(end_r);
    const Eigen::Vector3d v_0 = VP.tail<3>() + VP.head<3>().cross(end_0);
    gap_vel = std::max(gap_vel, (v_r - v_0).norm());
  }
  s.closure_pos = gap;
  s.closure_rot = gap_rot;
  s.closure_vel = gap_vel;
  s.energy = energy;
}

// The first quantity of s that is not finite ("energy", "a body's position",
// ...), or nullptr.
inline const char* non_finite_field(const Snapshot& s) {
  auto finite = [](const std::vector<double>& v) {
    for (double x : v)
      if (!std::isfinite(x)) return false;
    return true;
  };
  if (!std::isfinite(s.t)) return "the time";
  if (!finite(s.q_a)) return "an actuated position";
  if (!finite(s.qd_a)) return "an actuated rate";
  if (!finite(s.tau_a)) return "an actuator effort";
  for (const BodyState& b : s.bodies) {
    if (!b.x.allFinite()) return "a body's position";
    if (!b.v.allFinite() || !b.w.allFinite()) return "a body's velocity";
    if (!b.q.coeffs().allFinite()) return "a body's orientation";
  }
  for (const JointState& j : s.joints)
    if (!j.p.allFinite() || !j.axis.allFinite()) return "a joint's position or axis";
  for (const Eigen::Vector3d& e : s.chain_ends)
    if (!e.allFinite()) return "a chain's end";
  if (!std::isfinite(s.closure_pos) || !std::isfinite(s.closure_rot) || !std::isfinite(s.closure_vel))
    return "the loop-closure residual";
  if (!std::isfinite(s.energy)) return "the energy";
  if (!std::isfinite(s.work)) return "the work";
  return nullptr;
}

// The potential energy of a snapshot's bodies (platform first, then each
// chain's, as fill_observables orders them).
template <int N>
double snapshot_potential(const Model<N>& model, const Eigen::Vector3d& gravity, const Snapshot& s) {
  double v = -model.platform.mass * gravity.dot(s.bodies[0].x);
  int k = 1;
  for (const auto& c : model.chains)
    for (int bi = 0; bi < c.n_bodies; ++bi) v -= c.bodies[bi].mass * gravity.dot(s.bodies[k++].x);
  return v;
}

}  // namespace loopsim
