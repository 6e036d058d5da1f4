// GraphOdeWorld (graph_ode_world.hpp): build at the closed start, step, and
// read the tree coordinates and the closure back from the body poses.
#include "sim/ode/graph_ode_world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "sim/algorithm/graph_partition.hpp"
#include "sim/algorithm/observables.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/ode_world_impl.hpp"

namespace loopsim {
namespace {

Eigen::Vector3d vec(const dReal* p) { return {p[0], p[1], p[2]}; }

// The rotation vector's sine part of R: |vee(R - R^T)| / 2 = sin(angle),
// accurate near the identity (where acos of the trace is not).
double small_angle(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d S = R - R.transpose();
  return 0.5 * Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0)).norm();
}

const char* cut_kind_label(CutKind k) {
  switch (k) {
    case CutKind::Weld: return "weld";
    case CutKind::Point: return "point";
    case CutKind::Revolute: return "revolute";
    case CutKind::Universal: return "universal";
    case CutKind::Prismatic: return "prismatic";
    case CutKind::Planar3: return "planar";
  }
  return "?";
}

}  // namespace

struct GraphOdeWorld::Impl {
  GraphMechanism g;
  GraphData d;  // poses of the mechanism's bodies: at build, then read from ODE
  Eigen::Vector3d gravity;
  OdeSettings settings;
  double dt = 1e-3;
  long steps = 0;
  dWorldID world = nullptr;
  std::vector<dBodyID> bodies;  // by graph body index; [0] (the ground) null
  std::vector<double> ode_mass;
  std::vector<Eigen::Matrix3d> ode_inertia;  // body frame, about the COM
  std::vector<dJointID> tree, cuts;
  GraphOdeJointCounts counts;
  int stand_ins = 0;
  Eigen::VectorXd q, raw, tau;  // raw: the last wrapped hinge angle

  ~Impl() {
    if (world) dWorldDestroy(world);  // and its bodies and joints
  }

  dBodyID body(int b) const { return b == 0 ? nullptr : bodies[b]; }

  void build(const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0);
  void add_body(int b, double m_ref, double i_ref);
  void add_tree_joint(int j);
  void add_cut(int c, const Eigen::VectorXd& q0);

  // d.R, d.p of every body from the ODE bodies (origin = COM - R com).
  void read_poses() {
    for (int b = 1; b < d.nb; ++b) {
      const dReal* R = dBodyGetRotation(bodies[b]);  // 3x4, row-major
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) d.R[b](i, k) = R[4 * i + k];
      d.p[b] = vec(dBodyGetPosition(bodies[b])) - d.R[b] * g.bodies[b].com;
    }
  }

  // Joint j's frame at the parent's current pose.
  void joint_frame(int j, Eigen::Matrix3d& Rj, Eigen::Vector3d& pj) const {
    const GraphJoint& gj = g.joints[j];
    Rj = d.R[gj.parent] * gj.origin.R;
    pj = d.p[gj.parent] + d.R[gj.parent] * gj.origin.p;
  }

  // The turn of the child about joint j's axis, in (-pi, pi] (needs read_poses).
  double hinge_angle(int j) const {
    const GraphJoint& gj = g.joints[j];
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    joint_frame(j, Rj, pj);
    const Eigen::Matrix3d R_rel = Rj.transpose() * d.R[gj.child];
    const Eigen::Vector3d u = gj.axis.unitOrthogonal(), v = R_rel * u;
    return std::atan2(gj.axis.dot(u.cross(v)), u.dot(v));
  }

  double slide(int j) const {
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    joint_frame(j, Rj, pj);
    return (Rj * g.joints[j].axis).dot(d.p[g.joints[j].child] - pj);
  }

  // q from the poses: hinge angles unwrapped from the last ones.
  void read_coordinates() {
    read_poses();
    for (int j = 0; j < d.n; ++j) {
      if (g.joints[j].type == JointType::Revolute) {
        const double a = hinge_angle(j);
        q[j] += std::remainder(a - raw[j], 2.0 * M_PI);
        raw[j] = a;
      } else {
        q[j] = slide(j);
      }
    }
  }

  Eigen::Vector3d angular_velocity(int b) const {
    return b == 0 ? Eigen::Vector3d::Zero() : vec(dBodyGetAngularVel(bodies[b]));
  }
  // Velocity of the material point x of body b.
  Eigen::Vector3d point_velocity(int b, const Eigen::Vector3d& x) const {
    if (b == 0) return Eigen::Vector3d::Zero();
    return vec(dBodyGetLinearVel(bodies[b])) + angular_velocity(b).cross(x - vec(dBodyGetPosition(bodies[b])));
  }
};

void GraphOdeWorld::Impl::add_body(int b, double m_ref, double i_ref) {
  const GraphBody& gb = g.bodies[b];
  double m = gb.mass;
  Eigen::Matrix3d I = 0.5 * (gb.inertia + gb.inertia.transpose());
  const double i_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues().minCoeff();
  const bool stand_in = !(m > kStandIn * m_ref) || !(i_min > kStandIn * i_ref);
  if (stand_in) {
    m = std::max(m, kStandIn * m_ref);
    I += Eigen::Matrix3d::Identity() * std::max(0.0, kStandIn * i_ref - std::min(i_min, 0.0));
    ++stand_ins;
  }
  const dBodyID id = dBodyCreate(world);
  dMass dm;
  dMassSetParameters(&dm, m, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  dBodySetMass(id, &dm);
  const Eigen::Vector3d x = d.p[b] + d.R[b] * gb.com;
  dBodySetPosition(id, x.x(), x.y(), x.z());
  const Eigen::Quaterniond r(d.R[b]);
  const dQuaternion dq = {r.w(), r.x(), r.y(), r.z()};
  dBodySetQuaternion(id, dq);
  // V = (w; v_O): v_O is the velocity of the body's point at the world origin
  const Eigen::Vector3d w = d.V[b].head<3>(), v = d.V[b].tail<3>() + w.cross(x);
  dBodySetLinearVel(id, v.x(), v.y(), v.z());
  dBodySetAngularVel(id, w.x(), w.y(), w.z());
  bodies[b] = id;
  ode_mass[b] = m;
  ode_inertia[b] = I;
}

void GraphOdeWorld::Impl::add_tree_joint(int j) {
  const GraphJoint& gj = g.joints[j];
  Eigen::Matrix3d Rj;
  Eigen::Vector3d pj;
  joint_frame(j, Rj, pj);
  const Eigen::Vector3d n = (Rj * gj.axis).normalized();
  dJointID id;
  if (gj.type == JointType::Revolute) {
    id = dJointCreateHinge(world, nullptr);
    dJointAttach(id, body(gj.child), body(gj.parent));
    dJointSetHingeAnchor(id, pj.x(), pj.y(), pj.z());
    dJointSetHingeAxis(id, n.x(), n.y(), n.z());
    ++counts.hinge;
  } else {
    id = dJointCreateSlider(world, nullptr);
    dJointAttach(id, body(gj.child), body(gj.parent));
    dJointSetSliderAxis(id, n.x(), n.y(), n.z());
    ++counts.slider;
  }
  tree[j] = id;
}

void GraphOdeWorld::Impl::add_cut(int c, const Eigen::VectorXd& q0) {
  const GraphCut& cut = g.cuts[c];
  const std::string what = "graph mechanism '" + g.name + "': ODE world: cuts[" + std::to_string(c) + "] (" +
                           cut.name + ", " + cut_kind_label(cut.kind) + ")";
  if (cut.kind == CutKind::Planar3) {
    // the fixed joint's rows must add no rank to the cut's (a planar mechanism)
    GraphMechanism welded = g;
    welded.cuts[c].kind = CutKind::Weld;
    GraphData dw = make_graph_data(welded, d.settings);
    graph_positions(welded, dw, q0);
    graph_constraints(welded, dw, false);
    graph_constraint_rank(dw);
    graph_positions(g, d, q0);
    graph_constraints(g, d, false);
    graph_constraint_rank(d);
    if (dw.rank > d.rank)
      throw InputError(what + ": the mechanism is not planar about z_a here (a weld has rank " +
                       std::to_string(dw.rank) + ", the cut " + std::to_string(d.rank) +
                       "), and ODE has no joint for a planar cut");
  }
  // world frames of the cut at the start
  const Eigen::Matrix3d Ra = d.R[cut.body_a] * cut.frame_a.R, Rb = d.R[cut.body_b] * cut.frame_b.R;
  const Eigen::Vector3d pa = d.p[cut.body_a] + d.R[cut.body_a] * cut.frame_a.p;
  // body 1 is b unless b is the ground (then a, with the world second)
  const bool b_first = cut.body_b != 0;
  const dBodyID b1 = body(b_first ? cut.body_b : cut.body_a), b2 = body(b_first ? cut.body_a : cut.body_b);
  const Eigen::Vector3d za = Ra.col(2).normalized(), zb = Rb.col(2).normalized();
  dJointID id = nullptr;
  switch (cut.kind) {
    case CutKind::Point:
      id = dJointCreateBall(world, nullptr);
      dJointAttach(id, b1, b2);
      dJointSetBallAnchor(id, pa.x(), pa.y(), pa.z());
      ++counts.ball;
      break;
    case CutKind::Revolute:
      id = dJointCreateHinge(world, nullptr);
      dJointAttach(id, b1, b2);
      dJointSetHingeAnchor(id, pa.x(), pa.y(), pa.z());
      dJointSetHingeAxis(id, za.x(), za.y(), za.z());
      ++counts.hinge;
      break;
    case CutKind::Universal: {
      // axis 1 is body 1's, axis 2 body 2's; ODE keeps them perpendicular,
      // so the second is made exactly so (they are to round-off when closed)
      const Eigen::Vector3d n1 = b_first ? zb : za, n2_raw = b_first ? za : zb;
      const Eigen::Vector3d n2 = (n2_raw - n1.dot(n2_raw) * n1).normalized();
      id = dJointCreateUniversal(world, nullptr);
      dJointAttach(id, b1, b2);
      dJointSetUniversalAnchor(id, pa.x(), pa.y(), pa.z());
      dJointSetUniversalAxis1(id, n1.x(), n1.y(), n1.z());
      dJointSetUniversalAxis2(id, n2.x(), n2.y(), n2.z());
      ++counts.universal;
      break;
    }
    case CutKind::Prismatic:
      id = dJointCreateSlider(world, nullptr);
      dJointAttach(id, b1, b2);
      dJointSetSliderAxis(id, za.x(), za.y(), za.z());
      ++counts.slider;
      break;
    case CutKind::Weld:
    case CutKind::Planar3:
      id = dJointCreateFixed(world, nullptr);
      dJointAttach(id, b1, b2);
      dJointSetFixed(id);
      ++counts.fixed;
      break;
  }
  cuts[c] = id;
}

void GraphOdeWorld::Impl::build(const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0) {
  const std::string where = "graph mechanism '" + g.name + "': ODE world: ";
  if (q0.size() != d.n || qd0.size() != d.n) throw InputError(where + "the start state has the wrong size");
  if (!q0.allFinite() || !qd0.allFinite()) throw InputError(where + "the start state is not finite");
  double m_ref = 0.0, i_ref = 0.0;
  for (int b = 1; b < d.nb; ++b) {
    m_ref = std::max(m_ref, g.bodies[b].mass);
    i_ref = std::max(i_ref, g.bodies[b].inertia.cwiseAbs().maxCoeff());
  }
  if (!(m_ref > 0.0) || !(i_ref > 0.0)) throw InputError(where + "every body is massless");
  graph_positions(g, d, q0);
  graph_velocities(g, d, qd0);
  bodies.assign(d.nb, nullptr);
  ode_mass.assign(d.nb, 0.0);
  ode_inertia.assign(d.nb, Eigen::Matrix3d::Zero());
  for (int b = 1; b < d.nb; ++b) add_body(b, m_ref, i_ref);
  tree.assign(d.n, nullptr);
  for (int j : d.order) add_tree_joint(j);
  cuts.assign(g.cuts.size(), nullptr);
  for (size_t c = 0; c < g.cuts.size(); ++c) add_cut(static_cast<int>(c), q0);
  // the coordinates read back from the bodies just placed, each hinge on the
  // turn nearest the given one
  read_poses();
  q = q0;
  raw.setZero(d.n);
  for (int j = 0; j < d.n; ++j) {
    if (g.joints[j].type != JointType::Revolute) {
      q[j] = slide(j);
      continue;
    }
    raw[j] = hinge_angle(j);
    q[j] = raw[j] + 2.0 * M_PI * std::round((q0[j] - raw[j]) / (2.0 * M_PI));
  }
  tau.setZero(d.n);
}

GraphOdeWorld::GraphOdeWorld(const GraphMechanism& g, const Eigen::Vector3d& gravity, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd, double dt, const OdeSettings& settings)
    : m_(std::make_unique<Impl>()) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("ODE world: the time step must be positive");
  ode_detail::init_ode_library();
  Impl& m = *m_;
  m.g = g;
  m.d = make_graph_data(m.g);
  m.gravity = gravity;
  m.settings = settings;
  m.dt = dt;
  dRandSetSeed(0);  // dWorldQuickStep shuffles its rows with ODE's global generator
  m.world = dWorldCreate();
  dWorldSetGravity(m.world, gravity.x(), gravity.y(), gravity.z());
  dWorldSetERP(m.world, settings.erp);
  dWorldSetCFM(m.world, settings.cfm);
  dWorldSetQuickStepNumIterations(m.world, settings.iterations);
  m.build(q, qd);
}

GraphOdeWorld::~GraphOdeWorld() = default;

void GraphOdeWorld::set_efforts(const Eigen::VectorXd& tau) {
  if (tau.size() != m_->d.n) throw InputError("ODE world: expected one effort per tree joint");
  m_->tau = tau;
}

void GraphOdeWorld::step() {
  Impl& m = *m_;
  for (int j = 0; j < m.d.n; ++j) {
    if (m.tau[j] == 0.0) continue;
    if (m.g.joints[j].type == JointType::Revolute) dJointAddHingeTorque(m.tree[j], m.tau[j]);
    else dJointAddSliderForce(m.tree[j], m.tau[j]);
  }
  if (m.settings.stepper == OdeStepper::World) dWorldStep(m.world, m.dt);
  else dWorldQuickStep(m.world, m.dt);
  ++m.steps;
  m.read_coordinates();
  if (!m.q.allFinite()) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "t = %.6f s: the ODE world diverged (the state is not finite)", time());
    throw SimulationError("graph mechanism '" + m.g.name + "': " + buf);
  }
}

double GraphOdeWorld::time() const { return static_cast<double>(m_->steps) * m_->dt; }
long GraphOdeWorld::steps() const { return m_->steps; }
double GraphOdeWorld::dt() const { return m_->dt; }
const Eigen::VectorXd& GraphOdeWorld::q() const { return m_->q; }
int GraphOdeWorld::body_count() const { return m_->d.nb - 1; }
GraphOdeJointCounts GraphOdeWorld::joint_counts() const { return m_->counts; }
int GraphOdeWorld::stand_in_bodies() const { return m_->stand_ins; }

Eigen::VectorXd GraphOdeWorld::qd() const {
  Impl& m = *m_;
  m.read_poses();
  Eigen::VectorXd qd(m.d.n);
  for (int j = 0; j < m.d.n; ++j) {
    const GraphJoint& gj = m.g.joints[j];
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    m.joint_frame(j, Rj, pj);
    const Eigen::Vector3d n = Rj * gj.axis, wp = m.angular_velocity(gj.parent);
    if (gj.type == JointType::Revolute) {
      qd[j] = n.dot(m.angular_velocity(gj.child) - wp);
    } else {
      // d/dt n . (p_c - p_j), n and p_j carried by the parent
      const Eigen::Vector3d pc = m.d.p[gj.child];
      qd[j] = wp.cross(n).dot(pc - pj) + n.dot(m.point_velocity(gj.child, pc) - m.point_velocity(gj.parent, pj));
    }
  }
  return qd;
}

double GraphOdeWorld::closure() const {
  Impl& m = *m_;
  m.read_poses();
  double worst = 0.0;
  for (int j = 0; j < m.d.n; ++j) {
    const GraphJoint& gj = m.g.joints[j];
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    m.joint_frame(j, Rj, pj);
    const Eigen::Vector3d n = Rj * gj.axis, dp = m.d.p[gj.child] - pj;
    if (gj.type == JointType::Revolute) {
      worst = std::max({worst, dp.norm(), n.cross(m.d.R[gj.child] * gj.axis).norm()});
    } else {
      worst = std::max({worst, (dp - n * n.dot(dp)).norm(), small_angle(Rj.transpose() * m.d.R[gj.child])});
    }
  }
  graph_constraints(m.g, m.d, false);  // every cut's rows at the ODE poses
  if (m.d.m) worst = std::max(worst, m.d.phi.cwiseAbs().maxCoeff());
  return worst;
}

double GraphOdeWorld::energy() const {
  const Impl& m = *m_;
  double e = 0.0;
  for (int b = 1; b < m.d.nb; ++b) {
    const dBodyID id = m.bodies[b];
    const dReal* Rp = dBodyGetRotation(id);
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) R(i, k) = Rp[4 * i + k];
    const GraphBody& gb = m.g.bodies[b];
    e += body_energy(gb.mass, R * gb.inertia * R.transpose(), vec(dBodyGetPosition(id)), vec(dBodyGetLinearVel(id)),
                     vec(dBodyGetAngularVel(id)), m.gravity);
  }
  return e;
}

}  // namespace loopsim
