#include "sim/ode/ode_world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "sim/model/error.hpp"
#include "sim/algorithm/observables.hpp"

namespace loopsim {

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

namespace {

// dInitODE2 once per process, dCloseODE at exit.
struct OdeLibrary {
  OdeLibrary() { dInitODE2(0); }
  ~OdeLibrary() { dCloseODE(); }
};
void init_ode() { static OdeLibrary library; }

constexpr double kIntersectTol = 1e-9;  // m: axes of a universal or ball must meet within this
constexpr double kPerpTol = 1e-9;       // |cos| of the two universal axes

Eigen::Vector3d vec(const dReal* p) { return {p[0], p[1], p[2]}; }

enum class Kind { Hinge, Slider, Universal, Ball };

// Pose and velocity of a body (or of the world: identity, at rest).
struct BodyFrame {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Vector3d point(const Eigen::Vector3d& local) const { return x + R * local; }
  Eigen::Vector3d point_velocity(const Eigen::Vector3d& world_point) const { return v + w.cross(world_point - x); }
  Eigen::Vector3d to_local(const Eigen::Vector3d& world_point) const { return R.transpose() * (world_point - x); }
};

// One ODE joint: a group of consecutive mechanism joints of one chain.
struct JointRecord {
  Kind kind = Kind::Hinge;
  dJointID id = nullptr;
  int parent = -1, child = 0;  // Snapshot body indices; parent -1 is the world
  Eigen::Vector3d a_p, a_c;    // the anchor in the parent / child body frame
  Eigen::Vector3d n_p, n_c;    // axis in the parent / child frame (universal: first / second axis)
  Eigen::Quaterniond q_rel0;   // slider: parent^-1 * child at the start
};

// Where Snapshot::joints[k] is read from: a point and an axis carried by one
// body, or (the middle axis of a ball) the cross product of its neighbours.
struct JointView {
  int body = -1;
  Eigen::Vector3d p, axis;  // in the body frame
  bool middle = false;      // axis = sign * unit(axis(k - 1) x axis(k + 1))
  double sign = 1.0;
};

const char* joint_type_name(JointType t) { return t == JointType::Revolute ? "revolute" : "prismatic"; }

double distance_to_line(const Eigen::Vector3d& x, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = x - p;
  return (d - n * n.dot(d)).norm();
}

}  // namespace

struct OdeWorld::Impl {
  Scene scene;
  OdeSettings settings;
  double dt = 1e-3;
  long steps = 0;
  long steps_per_control = 1;
  dWorldID world = nullptr;
  std::vector<dBodyID> bodies;
  std::vector<double> mass;
  std::vector<Eigen::Matrix3d> inertia;  // body frame, about the centre of mass
  std::vector<JointRecord> joints;
  std::vector<JointView> views;  // chain-major, every mechanism joint
  std::vector<int> chain_end;    // per chain: index into joints of its last group
  // actuation, one per chain
  std::vector<int> act;                            // index into joints
  std::vector<double> q_start, q, qd, tau, raw;    // raw: last wrapped hinge angle
  std::vector<double> q_prev;                      // q before the step (sized once)
  double work = 0.0;

  ~Impl() {
    if (world) dWorldDestroy(world);  // destroys its bodies and joints
  }

  BodyFrame frame(int b) const {
    BodyFrame f;
    if (b < 0) return f;
    const dBodyID id = bodies[b];
    f.x = vec(dBodyGetPosition(id));
    const dReal* q = dBodyGetQuaternion(id);
    f.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    const dReal* R = dBodyGetRotation(id);  // 3x4, row-major
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) f.R(i, j) = R[4 * i + j];
    f.v = vec(dBodyGetLinearVel(id));
    f.w = vec(dBodyGetAngularVel(id));
    return f;
  }

  void read_actuated() {
    for (size_t r = 0; r < act.size(); ++r) {
      const JointRecord& j = joints[act[r]];
      if (j.kind == Kind::Hinge) {
        const double a = dJointGetHingeAngle(j.id);  // wraps at +-pi: unwrap
        q[r] += std::remainder(a - raw[r], 2.0 * M_PI);
        raw[r] = a;
        qd[r] = dJointGetHingeAngleRate(j.id);
      } else {
        q[r] = q_start[r] + dJointGetSliderPosition(j.id);
        // ODE's rate is ax . (v1 - v2) of the two centres of mass; when they
        // lie off the axis and the leg turns, the extension rate also has
        // -ax . (w2 x (c1 - c2)) (the axis turns with the bodies)
        qd[r] = dJointGetSliderPositionRate(j.id);
        if (j.parent >= 0) {
          dVector3 ax;
          dJointGetSliderAxis(j.id, ax);
          const Eigen::Vector3d c = vec(dBodyGetPosition(bodies[j.child])) - vec(dBodyGetPosition(bodies[j.parent]));
          qd[r] -= vec(ax).dot(vec(dBodyGetAngularVel(bodies[j.parent])).cross(c));
        }
      }
    }
  }

  void update_control() {
    const double t = static_cast<double>(steps) * dt;
    for (size_t r = 0; r < act.size(); ++r) tau[r] = scene.actuator.effort(static_cast<int>(r), t, q[r], qd[r]);
  }

  void build(const Snapshot& start);
  void add_chain(int r, int first_body, int joint_base, const Snapshot& start);
};

void OdeWorld::Impl::build(const Snapshot& start) {
  const MechanismDesc& md = scene.mechanism;
  const std::string where = md.file + ": ODE world: ";
  // bodies, in Snapshot order
  std::vector<const BodyDesc*> descs{&md.platform};
  for (const ChainDesc& c : md.chains)
    for (const BodyDesc& b : c.bodies) descs.push_back(&b);
  if (start.bodies.size() != descs.size()) throw InputError(where + "the start snapshot does not match the mechanism");
  for (size_t b = 0; b < descs.size(); ++b) {
    const BodyDesc& bd = *descs[b];
    const BodyState& bs = start.bodies[b];
    const Eigen::Matrix3d I = 0.5 * (bd.inertia + bd.inertia.transpose());
    if (!(bd.mass > 0.0) || !(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff() > 0.0))
      throw InputError(where + "body '" + bd.name + "' needs a positive mass and a positive definite inertia");
    dBodyID id = dBodyCreate(world);
    dMass dm;
    dMassSetParameters(&dm, bd.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    dBodySetMass(id, &dm);
    dBodySetPosition(id, bs.x.x(), bs.x.y(), bs.x.z());
    const Eigen::Quaterniond q = bs.q.normalized();
    const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
    dBodySetQuaternion(id, dq);
    dBodySetLinearVel(id, bs.v.x(), bs.v.y(), bs.v.z());
    dBodySetAngularVel(id, bs.w.x(), bs.w.y(), bs.w.z());
    bodies.push_back(id);
    mass.push_back(bd.mass);
    inertia.push_back(I);
  }
  // joints, chain by chain
  const int n_chains = static_cast<int>(md.chains.size());
  act.assign(n_chains, -1);
  chain_end.assign(n_chains, -1);
  int first_body = 1, joint_base = 0;
  for (int r = 0; r < n_chains; ++r) {
    add_chain(r, first_body, joint_base, start);
    first_body += static_cast<int>(md.chains[r].bodies.size());
    joint_base += static_cast<int>(md.chains[r].joints.size());
  }
  q_start = start.q_a;
  q = q_start;
  q_prev = q_start;
  qd.assign(n_chains, 0.0);
  tau.assign(n_chains, 0.0);
  raw.assign(n_chains, 0.0);
  read_actuated();
}

void OdeWorld::Impl::add_chain(int r, int first_body, int joint_base, const Snapshot& start) {
  const ChainDesc& c = scene.mechanism.chains[r];
  const int nj = static_cast<int>(c.joints.size());
  const std::string where = scene.mechanism.file + ": ODE world: chain '" + c.name + "': ";
  // body carried by each link: -1 massless, 0 the platform (the last link)
  std::vector<int> link_body(nj, -1);
  for (size_t b = 0; b < c.bodies.size(); ++b) {
    const int link = c.bodies[b].link;
    if (link == nj - 1) throw InputError(where + "a body on the last link (rigid with the platform) is not supported");
    if (link_body[link] >= 0) throw InputError(where + "two bodies on link '" + c.joints[link].name + "'");
    link_body[link] = first_body + static_cast<int>(b);
  }
  link_body[nj - 1] = 0;
  if (static_cast<int>(start.joints.size()) < joint_base + nj)
    throw InputError(where + "the start snapshot does not match the mechanism");

  int parent = -1;
  for (int j0 = 0; j0 < nj;) {
    int j1 = j0;
    while (link_body[j1] < 0) ++j1;  // ends at a massive link or at the last one
    const int count = j1 - j0 + 1;
    const int child = link_body[j1];
    std::string names = c.joints[j0].name;
    for (int k = j0 + 1; k <= j1; ++k) names += "+" + c.joints[k].name;
    const JointState& js0 = start.joints[joint_base + j0];
    JointRecord rec;
    rec.parent = parent;
    rec.child = child;
    bool all_revolute = true;
    for (int k = j0; k <= j1; ++k) all_revolute = all_revolute && c.joints[k].type == JointType::Revolute;
    if (count == 1) {
      rec.kind = all_revolute ? Kind::Hinge : Kind::Slider;
    } else if (all_revolute && (count == 2 || count == 3)) {
      for (int k = j0 + 1; k <= j1; ++k) {
        const JointState& js = start.joints[joint_base + k];
        if (distance_to_line(js0.p, js.p, js.axis) > kIntersectTol)
          throw InputError(where + "joints " + names + ": the axes must meet in one point to form a " +
                           (count == 2 ? "universal" : "spherical") + " joint");
      }
      rec.kind = count == 2 ? Kind::Universal : Kind::Ball;
    } else {
      std::string types;
      for (int k = j0; k <= j1; ++k) types += std::string(types.empty() ? "" : ", ") + joint_type_name(c.joints[k].type);
      throw InputError(where + "joints " + names + " (" + types +
                       ") joined by massless links have no ODE joint (hinge, slider, universal, ball)");
    }
    for (int k = j0; k <= j1; ++k)
      if (c.joints[k].actuated) {
        if (count != 1)
          throw InputError(where + "actuated joint '" + c.joints[k].name + "' inside a universal or spherical joint");
        act[r] = static_cast<int>(joints.size());
      }

    const BodyFrame fp = frame(parent), fc = frame(child);
    const dBodyID b_child = bodies[child];
    const dBodyID b_parent = parent < 0 ? nullptr : bodies[parent];
    const Eigen::Vector3d a = js0.p;
    const Eigen::Vector3d n0 = js0.axis.normalized();
    switch (rec.kind) {
      case Kind::Hinge:
        rec.id = dJointCreateHinge(world, nullptr);
        dJointAttach(rec.id, b_child, b_parent);
        dJointSetHingeAnchor(rec.id, a.x(), a.y(), a.z());
        dJointSetHingeAxis(rec.id, n0.x(), n0.y(), n0.z());
        rec.n_p = fp.R.transpose() * n0;
        rec.n_c = fc.R.transpose() * n0;
        break;
      case Kind::Slider:
        rec.id = dJointCreateSlider(world, nullptr);
        dJointAttach(rec.id, b_child, b_parent);
        dJointSetSliderAxis(rec.id, n0.x(), n0.y(), n0.z());
        rec.n_p = fp.R.transpose() * n0;
        rec.n_c = fc.R.transpose() * n0;
        rec.q_rel0 = fp.q.conjugate() * fc.q;
        break;
      case Kind::Universal: {
        // axis 1 belongs to body 1 (the child: the second revolute), axis 2 to
        // body 2 (the parent: the first); set exactly perpendicular.
        const Eigen::Vector3d n1 = start.joints[joint_base + j1].axis.normalized();
        const double c12 = n1.dot(n0);
        if (std::abs(c12) > kPerpTol)
          throw InputError(where + "joints " + names + ": the two axes of a universal joint must be perpendicular");
        const Eigen::Vector3d n2 = (n0 - c12 * n1).normalized();
        rec.id = dJointCreateUniversal(world, nullptr);
        dJointAttach(rec.id, b_child, b_parent);
        dJointSetUniversalAnchor(rec.id, a.x(), a.y(), a.z());
        dJointSetUniversalAxis1(rec.id, n1.x(), n1.y(), n1.z());
        dJointSetUniversalAxis2(rec.id, n2.x(), n2.y(), n2.z());
        rec.n_p = fp.R.transpose() * n2;
        rec.n_c = fc.R.transpose() * n1;
        break;
      }
      case Kind::Ball:
        rec.id = dJointCreateBall(world, nullptr);
        dJointAttach(rec.id, b_child, b_parent);
        dJointSetBallAnchor(rec.id, a.x(), a.y(), a.z());
        break;
    }
    rec.a_p = fp.to_local(a);
    rec.a_c = fc.to_local(a);
    // Snapshot::joints views: the first joint of a group is carried by the
    // parent, the others by the child; a ball's middle axis is perpendicular
    // to both neighbours.
    for (int k = j0; k <= j1; ++k) {
      const JointState& js = start.joints[joint_base + k];
      JointView v;
      const bool on_parent = k == j0 && rec.kind != Kind::Slider;
      const BodyFrame& f = on_parent ? fp : fc;
      v.body = on_parent ? parent : child;
      v.p = f.to_local(count == 1 ? js.p : a);
      v.axis = f.R.transpose() * js.axis;
      if (rec.kind == Kind::Ball && k == j0 + 1) {
        const Eigen::Vector3d nb = start.joints[joint_base + j0].axis, nc = start.joints[joint_base + j1].axis;
        const Eigen::Vector3d cr = nb.cross(nc);
        if (std::abs(js.axis.dot(nb)) < kPerpTol && std::abs(js.axis.dot(nc)) < kPerpTol && cr.norm() > 1e-6) {
          v.middle = true;
          v.sign = cr.dot(js.axis) >= 0 ? 1.0 : -1.0;
        }
      }
      views.push_back(v);
    }
    joints.push_back(rec);
    parent = child;
    j0 = j1 + 1;
  }
  chain_end[r] = static_cast<int>(joints.size()) - 1;
  if (act[r] < 0) throw InputError(where + "no actuated joint");
}

OdeWorld::OdeWorld(const Scene& scene, const Snapshot& start) : m_(std::make_unique<Impl>()) {
  init_ode();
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
