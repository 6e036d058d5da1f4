// Builds OdeWorld's bodies and joints (ode_world_impl.hpp) from the
// mechanism and the minimal model's start snapshot: one body per rigid body,
// and per chain its joints grouped at the massless links into hinges,
// sliders, universals and balls, each set at the start pose.
#include <Eigen/Eigenvalues>

#include "sim/model/error.hpp"
#include "sim/ode/ode_world_impl.hpp"

namespace loopsim {
using namespace ode_detail;
namespace {

const char* joint_type_name(JointType t) { return t == JointType::Revolute ? "revolute" : "prismatic"; }

double distance_to_line(const Eigen::Vector3d& x, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = x - p;
  return (d - n * n.dot(d)).norm();
}

// The body carried by each link of chain c: -1 massless, 0 the platform (the
// last link); first_body: the chain's first body in Snapshot order.
std::vector<int> link_bodies(const ChainDesc& c, int first_body, const std::string& where) {
  const int nj = static_cast<int>(c.joints.size());
  std::vector<int> link_body(nj, -1);
  for (size_t b = 0; b < c.bodies.size(); ++b) {
    const int link = c.bodies[b].link;
    if (link == nj - 1) throw InputError(where + "a body on the last link (rigid with the platform) is not supported");
    if (link_body[link] >= 0) throw InputError(where + "two bodies on link '" + c.joints[link].name + "'");
    link_body[link] = first_body + static_cast<int>(b);
  }
  link_body[nj - 1] = 0;
  return link_body;
}

// The ODE joint of the group of joints j0..j1 of chain c (names: theirs, joined by "+").
Kind group_kind(const ChainDesc& c, int j0, int j1, int joint_base, const Snapshot& start, const std::string& names,
                const std::string& where) {
  const int count = j1 - j0 + 1;
  const JointState& js0 = start.joints[joint_base + j0];
  bool all_revolute = true;
  for (int k = j0; k <= j1; ++k) all_revolute = all_revolute && c.joints[k].type == JointType::Revolute;
  if (count == 1) return all_revolute ? Kind::Hinge : Kind::Slider;
  if (all_revolute && (count == 2 || count == 3)) {
    for (int k = j0 + 1; k <= j1; ++k) {
      const JointState& js = start.joints[joint_base + k];
      if (distance_to_line(js0.p, js.p, js.axis) > kIntersectTol)
        throw InputError(where + "joints " + names + ": the axes must meet in one point to form a " +
                         (count == 2 ? "universal" : "spherical") + " joint");
    }
    return count == 2 ? Kind::Universal : Kind::Ball;
  }
  std::string types;
  for (int k = j0; k <= j1; ++k) types += std::string(types.empty() ? "" : ", ") + joint_type_name(c.joints[k].type);
  throw InputError(where + "joints " + names + " (" + types +
                   ") joined by massless links have no ODE joint (hinge, slider, universal, ball)");
}

}  // namespace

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
  const std::vector<int> link_body = link_bodies(c, first_body, where);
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
    rec.kind = group_kind(c, j0, j1, joint_base, start, names, where);
    for (int k = j0; k <= j1; ++k)
      if (c.joints[k].actuated) {
        if (count != 1)
          throw InputError(where + "actuated joint '" + c.joints[k].name + "' inside a universal or spherical joint");
        act[r] = static_cast<int>(joints.size());
      }
    const BodyFrame fp = frame(parent), fc = frame(child);
    create_joint(rec, fp, fc, js0, start.joints[joint_base + j1], where + "joints " + names);
    add_views(rec, fp, fc, j0, j1, joint_base, start);
    joints.push_back(rec);
    parent = child;
    j0 = j1 + 1;
  }
  chain_end[r] = static_cast<int>(joints.size()) - 1;
  if (act[r] < 0) throw InputError(where + "no actuated joint");
}

// The ODE joint of rec.kind between rec.child and rec.parent at js0 (js1: the
// group's last joint), its anchor and axes in both bodies' frames (fp, fc).
void OdeWorld::Impl::create_joint(JointRecord& rec, const BodyFrame& fp, const BodyFrame& fc, const JointState& js0,
                                  const JointState& js1, const std::string& what) {
  const dBodyID b_child = bodies[rec.child];
  const dBodyID b_parent = rec.parent < 0 ? nullptr : bodies[rec.parent];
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
      const Eigen::Vector3d n1 = js1.axis.normalized();
      const double c12 = n1.dot(n0);
      if (std::abs(c12) > kPerpTol)
        throw InputError(what + ": the two axes of a universal joint must be perpendicular");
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
}

// Snapshot::joints views of joints j0..j1: the first joint of a group is
// carried by the parent, the others by the child; a ball's middle axis is
// perpendicular to both neighbours.
void OdeWorld::Impl::add_views(const JointRecord& rec, const BodyFrame& fp, const BodyFrame& fc, int j0, int j1,
                               int joint_base, const Snapshot& start) {
  const int count = j1 - j0 + 1;
  const Eigen::Vector3d& a = start.joints[joint_base + j0].p;
  for (int k = j0; k <= j1; ++k) {
    const JointState& js = start.joints[joint_base + k];
    JointView v;
    const bool on_parent = k == j0 && rec.kind != Kind::Slider;
    const BodyFrame& f = on_parent ? fp : fc;
    v.body = on_parent ? rec.parent : rec.child;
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
}

}  // namespace loopsim
