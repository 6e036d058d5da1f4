#include "sim/ode/ode_world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/model/error.hpp"
#include "sim/algorithm/observables.hpp"
#include "sim/ode/ode_world_impl.hpp"

namespace loopsim {
using namespace ode_detail;

double ode_step(const Scene& s, const std::string& what) {
  const double dt = s.ode.dt > 0.0 ? s.ode.dt : s.solver.dt;
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError(what + ": ODE time step must be positive");
  if (s.actuator.kind != ActuatorLaw::Kind::None) {
    const double n = s.actuator.period / dt;
    if (std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
      throw InputError(what + ": ODE time step " + std::to_string(dt) + " s must divide the control period " +
                       std::to_string(s.actuator.period) + " s");
  }
  return dt;
}

namespace ode_detail {

// dInitODE2 once per process, dCloseODE at exit.
struct OdeLibrary {
  OdeLibrary() { dInitODE2(0); }
  ~OdeLibrary() { dCloseODE(); }
};
void init_ode_library() { static OdeLibrary library; }

}  // namespace ode_detail

OdeWorld::OdeWorld(const Scene& scene, const Snapshot& start) : m_(std::make_unique<Impl>()) {
  init_ode_library();
  Impl& m = *m_;
  m.scene = scene;
  m.settings = scene.ode;
  m.dt = ode_step(scene, scene.file + ": field 'ode.dt'");
  if (scene.actuator.kind != ActuatorLaw::Kind::None) m.steps_per_control = std::lround(scene.actuator.period / m.dt);
  dRandSetSeed(0);  // dWorldQuickStep shuffles its rows with ODE's global generator
  m.world = dWorldCreate();
  dWorldSetGravity(m.world, scene.gravity.x(), scene.gravity.y(), scene.gravity.z());
  dWorldSetERP(m.world, m.settings.erp);
  dWorldSetCFM(m.world, m.settings.cfm);
  dWorldSetQuickStepNumIterations(m.world, m.settings.iterations);
  m.build(start);
  if (m.settings.drive == OdeDrive::Law) m.update_control();
  else set_effort(start.tau_a);
}

OdeWorld::~OdeWorld() = default;

double OdeWorld::time() const { return static_cast<double>(m_->steps) * m_->dt; }
long OdeWorld::steps() const { return m_->steps; }
double OdeWorld::dt() const { return m_->dt; }
int OdeWorld::body_count() const { return static_cast<int>(m_->bodies.size()); }

OdeJointCounts OdeWorld::joint_counts() const {
  OdeJointCounts n;
  for (const JointRecord& j : m_->joints) {
    switch (j.kind) {
      case Kind::Hinge: ++n.hinge; break;
      case Kind::Slider: ++n.slider; break;
      case Kind::Universal: ++n.universal; break;
      case Kind::Ball: ++n.ball; break;
    }
  }
  return n;
}

void OdeWorld::set_effort(const std::vector<double>& tau) {
  if (tau.size() != m_->tau.size()) throw InputError("ODE world: expected one effort per actuated joint");
  m_->tau = tau;
}

void OdeWorld::step() {
  Impl& m = *m_;
  if (m.settings.drive == OdeDrive::Law && m.steps % m.steps_per_control == 0) m.update_control();
  for (size_t r = 0; r < m.act.size(); ++r) {
    const JointRecord& j = m.joints[m.act[r]];
    if (j.kind == Kind::Hinge) dJointAddHingeTorque(j.id, m.tau[r]);
    else dJointAddSliderForce(j.id, m.tau[r]);
  }
  if (m.settings.stepper == OdeStepper::World) dWorldStep(m.world, m.dt);
  else dWorldQuickStep(m.world, m.dt);
  ++m.steps;
  std::copy(m.q.begin(), m.q.end(), m.q_prev.begin());
  m.read_actuated();
  for (size_t r = 0; r < m.act.size(); ++r) m.work += m.tau[r] * (m.q[r] - m.q_prev[r]);
  const Eigen::Vector3d x = vec(dBodyGetPosition(m.bodies[0]));
  if (!x.allFinite()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, ": t = %.6f s: the ODE world diverged (the state is not finite)", time());
    throw SimulationError(m.scene.file + buf);
  }
}

void OdeWorld::observe(Snapshot& s) const {
  const Impl& m = *m_;
  s.t = time();
  s.q_a = m.q;
  s.qd_a = m.qd;
  s.tau_a = m.tau;
  const int nb = static_cast<int>(m.bodies.size());
  std::vector<BodyFrame> f(nb);
  s.bodies.resize(nb);
  double energy = 0.0;
  for (int b = 0; b < nb; ++b) {
    f[b] = m.frame(b);
    BodyState& bs = s.bodies[b];
    bs.x = f[b].x;
    bs.v = f[b].v;
    bs.w = f[b].w;
    bs.q = f[b].q;
    energy += body_energy(m.mass[b], f[b].R * m.inertia[b] * f[b].R.transpose(), bs.x, bs.v, bs.w, m.scene.gravity);
  }
  const BodyFrame world;
  auto fr = [&](int b) -> const BodyFrame& { return b < 0 ? world : f[b]; };
  double gap = 0.0, gap_rot = 0.0, gap_vel = 0.0;
  for (const JointRecord& j : m.joints) {
    const BodyFrame &fp = fr(j.parent), &fc = fr(j.child);
    const Eigen::Vector3d A_p = fp.point(j.a_p), A_c = fc.point(j.a_c);
    Eigen::Vector3d d = A_c - A_p;
    Eigen::Vector3d dv = fc.point_velocity(A_c) - fp.point_velocity(A_p);
    double rot = 0.0;
    const Eigen::Vector3d n_p = fp.R * j.n_p, n_c = fc.R * j.n_c;
    switch (j.kind) {
      case Kind::Hinge: rot = std::atan2(n_p.cross(n_c).norm(), n_p.dot(n_c)); break;
      case Kind::Universal: rot = std::abs(std::asin(std::clamp(n_p.dot(n_c), -1.0, 1.0))); break;
      case Kind::Slider:
        d -= n_p * n_p.dot(d);
        dv -= n_p * n_p.dot(dv);
        rot = j.q_rel0.angularDistance(fp.q.conjugate() * fc.q);
        break;
      case Kind::Ball: break;
    }
    gap = std::max(gap, d.norm());
    gap_vel = std::max(gap_vel, dv.norm());
    gap_rot = std::max(gap_rot, rot);
  }
  s.joints.resize(m.views.size());
  size_t k = 0;
  for (size_t r = 0; r < m.act.size(); ++r) {
    const ChainDesc& c = m.scene.mechanism.chains[r];
    for (size_t j = 0; j < c.joints.size(); ++j, ++k) {
      const JointView& v = m.views[k];
      JointState& js = s.joints[k];
      js.type = c.joints[j].type;
      js.actuated = c.joints[j].actuated;
      js.p = fr(v.body).point(v.p);
      js.axis = fr(v.body).R * v.axis;
    }
  }
  for (size_t i = 0; i < m.views.size(); ++i)
    if (m.views[i].middle) s.joints[i].axis = m.views[i].sign * s.joints[i - 1].axis.cross(s.joints[i + 1].axis).normalized();
  s.chain_ends.resize(m.chain_end.size());
  for (size_t r = 0; r < m.chain_end.size(); ++r) {
    const JointRecord& j = m.joints[m.chain_end[r]];
    s.chain_ends[r] = fr(j.parent).point(j.a_p);
  }
  s.closure_pos = gap;
  s.closure_rot = gap_rot;
  s.closure_vel = gap_vel;
  s.energy = energy;
  s.work = m.work;
}

void OdeWorld::set_body_pose(int b, const Eigen::Vector3d& x, const Eigen::Quaterniond& q) {
  if (b < 0 || b >= body_count()) throw InputError("ODE world: no body " + std::to_string(b));
  const Eigen::Quaterniond u = q.normalized();
  const dQuaternion dq = {u.w(), u.x(), u.y(), u.z()};
  dBodySetPosition(m_->bodies[b], x.x(), x.y(), x.z());
  dBodySetQuaternion(m_->bodies[b], dq);
}

}  // namespace loopsim
