// Conversion of a fully parallel mechanism (mechanism.hpp: N chains from the
// base to one platform) into a GraphMechanism (graph_mechanism.hpp).
//
// Chain r's joint j becomes tree joint chain_joint(r, j) = offset_r + j, its
// child link becomes body 1 + chain_joint(r, j): the chains are branches of
// the tree from the ground. The platform is not a body of its own: it is
// rigidly carried by chain 0's last link, so its mass, centre of mass and
// inertia are merged into that body (through chain 0's platform_frame). Every
// other chain's end frame (its platform_frame) is then cut to chain 0's: a
// Weld for a spatial task, a Planar3 (x, y and the turn about z) for a planar
// one. The tree coordinates are the chain joint angles phi in the chain-major
// order of Model<N>::phi_index.
#pragma once

#include <string>
#include <vector>

#include "sim/model/graph_mechanism.hpp"
#include "sim/model/mechanism.hpp"

namespace loopsim {

// Mass, centre of mass and inertia about it of two rigid masses in one frame.
inline GraphBody merge_masses(const GraphBody& a, const GraphBody& b) {
  GraphBody s = a;
  s.mass = a.mass + b.mass;
  if (s.mass <= 0.0) {
    s.com.setZero();
    s.inertia = a.inertia + b.inertia;
    return s;
  }
  s.com = (a.mass * a.com + b.mass * b.com) / s.mass;
  auto shifted = [&](const GraphBody& x) {  // parallel axis theorem to s.com
    const Eigen::Vector3d r = x.com - s.com;
    return Eigen::Matrix3d(x.inertia + x.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  s.inertia = shifted(a) + shifted(b);
  return s;
}

// A BodyDesc's mass, centre of mass and inertia in a frame F, given `pose`, its
// own frame's pose in F.
inline GraphBody mass_in_frame(const BodyDesc& d, const Pose& pose) {
  GraphBody g;
  g.mass = d.mass;
  g.com = pose.p + pose.R * d.com;
  g.inertia = pose.R * d.inertia * pose.R.transpose();
  return g;
}

struct ChainGraphIndex {
  std::vector<int> first_joint;  // tree joint of chain r's joint 0
  int platform_body = 0;         // the body that carries the platform
  int chain_joint(int r, int j) const { return first_joint[r] + j; }
};

inline ChainGraphIndex chain_graph_index(const MechanismDesc& m) {
  ChainGraphIndex ix;
  int next = 0;
  for (const ChainDesc& c : m.chains) {
    ix.first_joint.push_back(next);
    next += static_cast<int>(c.joints.size());
  }
  ix.platform_body = m.chains.empty() ? 0 : ix.chain_joint(0, static_cast<int>(m.chains[0].joints.size()) - 1) + 1;
  return ix;
}

namespace graph_detail {

inline void add_chain(const ChainDesc& c, int first_joint, GraphMechanism& g) {
  for (size_t j = 0; j < c.joints.size(); ++j) {
    const JointDesc& jd = c.joints[j];
    const int child = first_joint + static_cast<int>(j) + 1;
    GraphJoint gj;
    gj.name = c.name + "/" + jd.name;
    gj.type = jd.type;
    gj.parent = j == 0 ? 0 : child - 1;
    gj.child = child;
    gj.origin = jd.origin;
    gj.axis = jd.axis;
    gj.actuated = jd.actuated;
    if (jd.limits_motion) {  // a "range"; a "branch" only picks the assembly, which the home targets do here
      gj.lower = jd.lower;
      gj.upper = jd.upper;
    }
    g.joints.push_back(gj);
    GraphBody body;
    body.name = c.name + "/link" + std::to_string(j);
    for (const BodyDesc& bd : c.bodies)
      if (bd.link == static_cast<int>(j)) body = merge_masses(body, mass_in_frame(bd, Pose{}));
    g.bodies.push_back(body);
  }
}

}  // namespace graph_detail

inline GraphMechanism graph_from_chains(const MechanismDesc& m) {
  GraphMechanism g;
  g.name = m.name;
  g.bodies.push_back(GraphBody{"ground", 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  const ChainGraphIndex ix = chain_graph_index(m);
  for (size_t r = 0; r < m.chains.size(); ++r) {
    if (m.chains[r].joints.empty())
      throw InputError("mechanism '" + m.name + "': chains[" + std::to_string(r) + "] (" + m.chains[r].name +
                       ").joints: empty");
    graph_detail::add_chain(m.chains[r], ix.first_joint[r], g);
  }
  if (m.chains.empty()) return g;
  GraphBody& carrier = g.bodies[ix.platform_body];
  const std::string carrier_name = carrier.name;
  carrier = merge_masses(carrier, mass_in_frame(m.platform, m.chains[0].platform_frame));
  carrier.name = carrier_name + "+" + (m.platform.name.empty() ? "platform" : m.platform.name);
  for (size_t r = 1; r < m.chains.size(); ++r) {
    GraphCut cut;
    cut.name = m.chains[r].name + "/platform";
    cut.kind = m.task == TaskSpace::Planar ? CutKind::Planar3 : CutKind::Weld;
    cut.body_a = ix.platform_body;
    cut.frame_a = m.chains[0].platform_frame;
    cut.body_b = ix.chain_joint(static_cast<int>(r), static_cast<int>(m.chains[r].joints.size()) - 1) + 1;
    cut.frame_b = m.chains[r].platform_frame;
    g.cuts.push_back(cut);
  }
  return g;
}

}  // namespace loopsim
