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

bool is_massless(const GraphBody& b) { return b.mass == 0.0 && b.inertia.isZero(0.0); }

// The signed turn about the unit n that takes `from` to `to` (their parts normal to n).
double turn_about(const Eigen::Vector3d& n, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return std::atan2(n.dot(from.cross(to)), from.dot(to) - n.dot(from) * n.dot(to));
}

// The point nearest to every line (p[i], n[i]) and its largest distance from one.
Eigen::Vector3d meeting_point(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& n,
                              double& miss) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Matrix3d normal = Eigen::Matrix3d::Identity() - n[i] * n[i].transpose();
    S += normal;
    r += normal * p[i];
  }
  const Eigen::Vector3d x = S.colPivHouseholderQr().solve(r);
  miss = 0.0;
  for (size_t i = 0; i < p.size(); ++i) miss = std::max(miss, n[i].cross(x - p[i]).norm());
  return x;
}

int rank_of(const Eigen::MatrixXd& A, double tolerance) {
  if (A.rows() == 0) return 0;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  qr.setThreshold(tolerance);
  qr.compute(A.transpose());
  return static_cast<int>(qr.rank());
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

// Tree revolutes in a row through massless bodies, their axes through one
// point: one ODE joint between the outer bodies (the massless ones get no
// ODE body; their poses follow from the outer ones).
struct SphericalGroup {
  std::vector<int> joints;  // in tree order, 2 (universal) or 3 (ball)
  int inner = 0, outer = 0;  // the first joint's parent, the last one's child
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // where the axes meet, world, at build
};

struct GraphOdeWorld::Impl {
  static constexpr double kAxesMeet = 1e-9;        // m: the largest miss of the axes' common point
  static constexpr double kBallIndependence = 1e-3;  // |det| of the ball's three axes at the start
  static constexpr double kPinLever = 1.0;         // m: a pin in the plane's distance rows

  GraphMechanism g;
  GraphData d;  // poses of the mechanism's bodies: at build, then read from ODE
  Eigen::Vector3d gravity;
  OdeSettings settings;
  double dt = 1e-3;
  long steps = 0;
  dWorldID world = nullptr;
  std::vector<dBodyID> bodies;  // by graph body index; null: the ground and the grouped massless bodies
  std::vector<dJointID> tree;   // by tree joint; null where it is in a group
  std::vector<SphericalGroup> groups;
  std::vector<int> group_of;  // by tree joint: its group, -1 for none
  GraphOdeJointCounts counts;
  int stand_ins = 0;
  Eigen::VectorXd q, raw, tau;  // raw: the last wrapped hinge angle

  ~Impl() {
    if (world) dWorldDestroy(world);  // and its bodies and joints
  }

  dBodyID body(int b) const { return b == 0 ? nullptr : bodies[b]; }

  void build(const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0);
  void find_groups();
  bool try_group(const std::vector<int>& joints);
  void add_body(int b, double m_ref, double i_ref);
  void add_tree_joint(int j);
  void add_group_joint(const SphericalGroup& s);
  void add_cut(int c, const Eigen::VectorXd& q0);
  bool out_of_plane_rows_redundant(int c) const;
  void add_planar_pin(dBodyID b1, dBodyID b2, const Eigen::Vector3d& pin, const Eigen::Matrix3d& Ra);
  void add_efforts() const;

  // Joint j's frame at the parent's current pose.
  void joint_frame(int j, Eigen::Matrix3d& Rj, Eigen::Vector3d& pj) const {
    const GraphJoint& gj = g.joints[j];
    Rj = d.R[gj.parent] * gj.origin.R;
    pj = d.p[gj.parent] + d.R[gj.parent] * gj.origin.p;
  }
  Eigen::Vector3d world_axis(int j) const {
    return d.R[g.joints[j].parent] * g.joints[j].origin.R * g.joints[j].axis;
  }

  // The child of revolute j placed at angle a on its parent's current pose.
  void place_child(int j, double a) {
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    joint_frame(j, Rj, pj);
    d.R[g.joints[j].child] = Rj * Eigen::AngleAxisd(a, g.joints[j].axis).toRotationMatrix();
    d.p[g.joints[j].child] = pj;
  }

  // d.R, d.p of every body: the ODE bodies' (origin = COM - R com), then the
  // grouped massless ones from them.
  void read_poses() {
    for (int b = 1; b < d.nb; ++b) {
      if (!bodies[b]) continue;
      const dReal* R = dBodyGetRotation(bodies[b]);  // 3x4, row-major
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) d.R[b](i, k) = R[4 * i + k];
      d.p[b] = vec(dBodyGetPosition(bodies[b])) - d.R[b] * g.bodies[b].com;
    }
    for (const SphericalGroup& s : groups) place_massless(s);
  }
  void place_massless(const SphericalGroup& s);
  void place_universal_cross(const SphericalGroup& s);
  void place_ball_crosses(const SphericalGroup& s);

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
    return body(b) ? vec(dBodyGetAngularVel(bodies[b])) : Eigen::Vector3d::Zero();
  }
  // Velocity of the material point x of body b.
  Eigen::Vector3d point_velocity(int b, const Eigen::Vector3d& x) const {
    if (!body(b)) return Eigen::Vector3d::Zero();
    return vec(dBodyGetLinearVel(bodies[b])) + angular_velocity(b).cross(x - vec(dBodyGetPosition(bodies[b])));
  }
  // The world axes of a group's joints at the current poses, one per column.
  Eigen::Matrix3Xd group_axes(const SphericalGroup& s) const {
    Eigen::Matrix3Xd N(3, s.joints.size());
    for (size_t i = 0; i < s.joints.size(); ++i) N.col(i) = world_axis(s.joints[i]);
    return N;
  }
  // The group's joint rates: the outer body's angular velocity relative to
  // the inner one's along its axes (least squares for a universal).
  Eigen::VectorXd group_rates(const SphericalGroup& s) const {
    const Eigen::Vector3d w = angular_velocity(s.outer) - angular_velocity(s.inner);
    return group_axes(s).colPivHouseholderQr().solve(w);
  }
};

// The universal's cross turned by the first angle so that the second axis,
// fixed in the outer body, is where the outer body has it.
void GraphOdeWorld::Impl::place_universal_cross(const SphericalGroup& s) {
  const int j1 = s.joints[0], j2 = s.joints[1];
  const Eigen::Vector3d n1 = world_axis(j1);
  const Eigen::Vector3d at_zero = d.R[g.joints[j1].parent] * g.joints[j1].origin.R * g.joints[j2].origin.R *
                                  g.joints[j2].axis;
  place_child(j1, turn_about(n1, at_zero, d.R[s.outer] * g.joints[j2].axis));
}

// The ball's two crosses: the third axis n3, fixed in the outer body, is
// Rot(n1, a1) Rot(b2, a2) b3, b2 and b3 the second and third axes at a1 = a2 = 0.
// n1 . n3 gives a2 (two branches), then a1 turns Rot(b2, a2) b3 onto n3; the
// branch nearest the last angles is taken.
void GraphOdeWorld::Impl::place_ball_crosses(const SphericalGroup& s) {
  const GraphJoint &j1 = g.joints[s.joints[0]], &j2 = g.joints[s.joints[1]], &j3 = g.joints[s.joints[2]];
  const Eigen::Matrix3d F1 = d.R[j1.parent] * j1.origin.R;
  const Eigen::Vector3d n1 = F1 * j1.axis, b2 = F1 * j2.origin.R * j2.axis;
  const Eigen::Vector3d b3 = F1 * j2.origin.R * j3.origin.R * j3.axis, n3 = d.R[s.outer] * j3.axis;
  // n1 . Rot(b2, a) b3 = A cos a + B sin a + C
  const double A = n1.dot(b3) - n1.dot(b2) * b2.dot(b3), B = n1.dot(b2.cross(b3)), C = n1.dot(b2) * b2.dot(b3);
  const double phase = std::atan2(B, A);
  const double spread = std::acos(std::clamp((n1.dot(n3) - C) / std::hypot(A, B), -1.0, 1.0));
  double best = INFINITY, a1 = 0.0, a2 = 0.0;
  for (double branch : {phase + spread, phase - spread}) {
    const Eigen::Vector3d v = Eigen::AngleAxisd(branch, b2) * b3;
    const double first = turn_about(n1, v, n3);
    const double miss = std::pow(std::remainder(first - raw[s.joints[0]], 2.0 * M_PI), 2) +
                        std::pow(std::remainder(branch - raw[s.joints[1]], 2.0 * M_PI), 2);
    if (miss < best) {
      best = miss;
      a1 = first;
      a2 = branch;
    }
  }
  place_child(s.joints[0], a1);
  place_child(s.joints[1], a2);
}

void GraphOdeWorld::Impl::place_massless(const SphericalGroup& s) {
  if (s.joints.size() == 2) place_universal_cross(s);
  else place_ball_crosses(s);
}

// A group where the joints' axes meet in one point at the start: two
// perpendicular ones (a universal) or three independent ones (a ball).
bool GraphOdeWorld::Impl::try_group(const std::vector<int>& joints) {
  std::vector<Eigen::Vector3d> p, n;
  for (int j : joints) {
    Eigen::Matrix3d Rj;
    Eigen::Vector3d pj;
    joint_frame(j, Rj, pj);
    p.push_back(pj);
    n.push_back((Rj * g.joints[j].axis).normalized());
  }
  double miss = 0.0;
  const Eigen::Vector3d centre = meeting_point(p, n, miss);
  if (!(miss < kAxesMeet)) return false;
  const bool universal = joints.size() == 2 && std::abs(n[0].dot(n[1])) < kAxesMeet;
  const bool ball = joints.size() == 3 && std::abs(n[0].dot(n[1].cross(n[2]))) > kBallIndependence;
  if (!universal && !ball) return false;
  SphericalGroup s;
  s.joints = joints;
  s.inner = g.joints[joints.front()].parent;
  s.outer = g.joints[joints.back()].child;
  s.centre = centre;
  for (int j : joints) group_of[j] = static_cast<int>(groups.size());
  groups.push_back(s);
  return true;
}

// From every revolute whose child is massless (no mass, no inertia, on no
// cut, the parent of one revolute only): the revolutes in a row through such
// bodies up to a body with mass, if there are 2 or 3 of them.
void GraphOdeWorld::Impl::find_groups() {
  std::vector<std::vector<int>> children(d.nb);
  std::vector<bool> on_cut(d.nb, false);
  for (int j = 0; j < d.n; ++j) children[g.joints[j].parent].push_back(j);
  for (const GraphCut& c : g.cuts) on_cut[c.body_a] = on_cut[c.body_b] = true;
  auto passes_through = [&](int b) {
    return is_massless(g.bodies[b]) && !on_cut[b] && children[b].size() == 1 &&
           g.joints[children[b][0]].type == JointType::Revolute;
  };
  group_of.assign(d.n, -1);
  for (int j : d.order) {
    if (g.joints[j].type != JointType::Revolute || group_of[j] >= 0) continue;
    std::vector<int> joints{j};
    for (int b = g.joints[j].child; passes_through(b) && joints.size() < 3; b = g.joints[joints.back()].child)
      joints.push_back(children[b][0]);
    if (joints.size() >= 2 && !is_massless(g.bodies[g.joints[joints.back()].child])) try_group(joints);
  }
}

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

// Attached (outer, inner): a universal's axis 1 is the last joint's (fixed in
// the outer body), axis 2 the first one's, made exactly perpendicular.
void GraphOdeWorld::Impl::add_group_joint(const SphericalGroup& s) {
  const Eigen::Vector3d& x = s.centre;
  dJointID id;
  if (s.joints.size() == 2) {
    const Eigen::Vector3d n1 = world_axis(s.joints[1]).normalized(), n2_raw = world_axis(s.joints[0]);
    const Eigen::Vector3d n2 = (n2_raw - n1.dot(n2_raw) * n1).normalized();
    id = dJointCreateUniversal(world, nullptr);
    dJointAttach(id, body(s.outer), body(s.inner));
    dJointSetUniversalAnchor(id, x.x(), x.y(), x.z());
    dJointSetUniversalAxis1(id, n1.x(), n1.y(), n1.z());
    dJointSetUniversalAxis2(id, n2.x(), n2.y(), n2.z());
    ++counts.universal;
  } else {
    id = dJointCreateBall(world, nullptr);
    dJointAttach(id, body(s.outer), body(s.inner));
    dJointSetBallAnchor(id, x.x(), x.y(), x.z());
    ++counts.ball;
  }
}

// Whether a revolute cut's three rows out of its plane (d . z_a and the two
// tilts) add nothing to the closure's rank at the start: a planar loop.
bool GraphOdeWorld::Impl::out_of_plane_rows_redundant(int c) const {
  int first = 0;
  for (int k = 0; k < c; ++k) first += cut_rows(g.cuts[k].kind);
  Eigen::MatrixXd in_plane(d.m - 3, d.n);
  in_plane << d.A.topRows(first + 2), d.A.bottomRows(d.m - first - 5);
  return rank_of(in_plane, d.settings.rank_tolerance) == rank_of(d.A, d.settings.rank_tolerance);
}

// The pin's two rows in the plane normal to z_a, as two distance rows: from
// the pin on body 1 to the points kPinLever along x_a and y_a from it on
// body 2 (to first order, d . x_a and d . y_a).
void GraphOdeWorld::Impl::add_planar_pin(dBodyID b1, dBodyID b2, const Eigen::Vector3d& pin,
                                         const Eigen::Matrix3d& Ra) {
  for (int axis = 0; axis < 2; ++axis) {
    const Eigen::Vector3d far = pin + kPinLever * Ra.col(axis).normalized();
    const dJointID id = dJointCreateDBall(world, nullptr);
    dJointAttach(id, b1, b2);
    dJointSetDBallAnchor1(id, pin.x(), pin.y(), pin.z());
    dJointSetDBallAnchor2(id, far.x(), far.y(), far.z());
    dJointSetDBallDistance(id, kPinLever);
    dJointSetDBallParam(id, dParamERP, settings.erp);
    dJointSetDBallParam(id, dParamCFM, settings.cfm);
    ++counts.distance;
  }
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
      if (out_of_plane_rows_redundant(c)) {
        add_planar_pin(b1, b2, pa, Ra);
        break;
      }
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
  graph_constraints(g, d, false);
  find_groups();
  bodies.assign(d.nb, nullptr);
  std::vector<bool> grouped_massless(d.nb, false);
  for (const SphericalGroup& s : groups)
    for (size_t i = 1; i < s.joints.size(); ++i) grouped_massless[g.joints[s.joints[i]].parent] = true;
  for (int b = 1; b < d.nb; ++b)
    if (!grouped_massless[b]) add_body(b, m_ref, i_ref);
  tree.assign(d.n, nullptr);
  for (int j : d.order)
    if (group_of[j] < 0) add_tree_joint(j);
  for (const SphericalGroup& s : groups) add_group_joint(s);
  for (size_t c = 0; c < g.cuts.size(); ++c) add_cut(static_cast<int>(c), q0);
  // the coordinates read back from the bodies just placed, each hinge on the
  // turn nearest the given one (the massless bodies on the branch of the
  // start's poses)
  raw.setZero(d.n);
  for (int j = 0; j < d.n; ++j)
    if (g.joints[j].type == JointType::Revolute) raw[j] = hinge_angle(j);
  read_poses();
  q = q0;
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

// The held efforts: a hinge's torque or a slider's force on its ODE joint; a
// group's efforts as the torque T on the outer body (-T on the inner one)
// whose components along the group's axes are the efforts (N^T T = tau).
void GraphOdeWorld::Impl::add_efforts() const {
  for (int j = 0; j < d.n; ++j) {
    if (tau[j] == 0.0 || group_of[j] >= 0) continue;
    if (g.joints[j].type == JointType::Revolute) dJointAddHingeTorque(tree[j], tau[j]);
    else dJointAddSliderForce(tree[j], tau[j]);
  }
  for (const SphericalGroup& s : groups) {
    Eigen::VectorXd t(s.joints.size());
    for (size_t i = 0; i < s.joints.size(); ++i) t[i] = tau[s.joints[i]];
    if (t.isZero(0.0)) continue;
    const Eigen::Matrix3Xd N = group_axes(s);
    const Eigen::Vector3d T = N * (N.transpose() * N).ldlt().solve(t);
    dBodyAddTorque(bodies[s.outer], T.x(), T.y(), T.z());
    if (body(s.inner)) dBodyAddTorque(bodies[s.inner], -T.x(), -T.y(), -T.z());
  }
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
  m.add_efforts();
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
int GraphOdeWorld::body_count() const {
  return static_cast<int>(std::count_if(m_->bodies.begin(), m_->bodies.end(), [](dBodyID b) { return b != nullptr; }));
}
GraphOdeJointCounts GraphOdeWorld::joint_counts() const { return m_->counts; }
int GraphOdeWorld::stand_in_bodies() const { return m_->stand_ins; }

Eigen::VectorXd GraphOdeWorld::qd() const {
  Impl& m = *m_;
  m.read_poses();
  Eigen::VectorXd qd(m.d.n);
  for (int j = 0; j < m.d.n; ++j) {
    if (m.group_of[j] >= 0) continue;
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
  for (const SphericalGroup& s : m.groups) {
    const Eigen::VectorXd rates = m.group_rates(s);
    for (size_t i = 0; i < s.joints.size(); ++i) qd[s.joints[i]] = rates[i];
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
    if (!id) continue;  // a grouped massless body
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
