// A general closed-chain mechanism as a graph: rigid bodies joined by a
// spanning tree of 1-DOF joints rooted at the fixed ground (body 0), plus cut
// constraints that close the loops (Kang & Freeman's "loop constraints" for an
// arbitrary topology, not only N chains to one platform).
//
// Conventions are those of mechanism.hpp: a joint's origin maps the parent
// body frame to the joint frame at q = 0, its unit axis is in the joint frame,
// and the child body frame is the joint frame moved by q (turned about the
// axis for a revolute, slid along it for a prismatic). A body's centre of mass
// and inertia (about the centre of mass) are in its own frame.
//
// A cut joins frame a (fixed on body a) to frame b (fixed on body b). Its rows
// (graph_constraints.hpp gives the residuals) are, with d = p_b - p_a and x_a,
// y_a, z_a the axes of frame a:
//   Weld       6: d . (x_a, y_a, z_a) and the three relative rotation rows
//   Point      3: d . (x_a, y_a, z_a)                 (a spherical joint)
//   Revolute   5: Point rows, x_a . z_b, y_a . z_b      (z_b along z_a)
//   Universal  4: Point rows, z_a . z_b                (the cross's two axes:
//                z_a fixed in body a, z_b fixed in body b, kept orthogonal)
//   Prismatic  5: d . (x_a, y_a) and the three rotation rows (slides on z_a)
//   Planar3    3: d . (x_a, y_a) and the rotation row about z_a (a weld in
//                the plane normal to z_a, for planar mechanisms)
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/error.hpp"
#include "sim/model/mechanism.hpp"

namespace loopsim {

struct GraphBody {
  std::string name;
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, body frame
};

struct GraphJoint {
  std::string name;
  JointType type = JointType::Revolute;
  int parent = 0;  // body index; 0 = ground
  int child = 1;   // body index, never 0
  Pose origin;     // parent body frame -> joint frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the joint frame
  bool actuated = false;
  // The joint's range (rad or m, "range" in the file): checked at the
  // assembled home and after every step (the scene's "limits" policy).
  double lower = -INFINITY, upper = INFINITY;
  bool has_range() const { return std::isfinite(lower) || std::isfinite(upper); }
};

enum class CutKind { Weld, Point, Revolute, Universal, Prismatic, Planar3 };

inline int cut_rows(CutKind k) {
  switch (k) {
    case CutKind::Weld: return 6;
    case CutKind::Point: return 3;
    case CutKind::Revolute: return 5;
    case CutKind::Universal: return 4;
    case CutKind::Prismatic: return 5;
    case CutKind::Planar3: return 3;
  }
  return 0;
}

struct GraphCut {
  std::string name;
  CutKind kind = CutKind::Weld;
  int body_a = 0, body_b = 0;
  Pose frame_a;  // body a frame -> cut frame a
  Pose frame_b;  // body b frame -> cut frame b
};

// Bodies 0..B (bodies[0] is the ground, its mass ignored), one tree joint per
// non-ground body (joint i's coordinate is q[i]), and the cuts.
struct GraphMechanism {
  std::string name;
  std::vector<GraphBody> bodies;
  std::vector<GraphJoint> joints;
  std::vector<GraphCut> cuts;

  int coordinates() const { return static_cast<int>(joints.size()); }
  int constraint_rows() const {
    int m = 0;
    for (const GraphCut& c : cuts) m += cut_rows(c.kind);
    return m;
  }
};

namespace graph_detail {

inline std::string joint_field(const GraphMechanism& g, size_t i) {
  return "joints[" + std::to_string(i) + "] (" + g.joints[i].name + ")";
}

[[noreturn]] inline void fail(const GraphMechanism& g, const std::string& what) {
  throw InputError("graph mechanism '" + g.name + "': " + what);
}

// The joint whose child each body is (-1 for the ground), checking that every
// non-ground body has exactly one.
inline std::vector<int> parent_joints(const GraphMechanism& g) {
  const int nb = static_cast<int>(g.bodies.size());
  std::vector<int> parent(nb, -1);
  for (size_t i = 0; i < g.joints.size(); ++i) {
    const GraphJoint& j = g.joints[i];
    const std::string f = joint_field(g, i);
    if (j.parent < 0 || j.parent >= nb) fail(g, f + ".parent: no body " + std::to_string(j.parent));
    if (j.child == 0) fail(g, f + ".child: the ground (body 0) has no parent joint");
    if (j.child < 0 || j.child >= nb) fail(g, f + ".child: no body " + std::to_string(j.child));
    if (parent[j.child] >= 0)
      fail(g, "bodies[" + std::to_string(j.child) + "] (" + g.bodies[j.child].name + "): two parent joints, " +
                  g.joints[parent[j.child]].name + " and " + j.name);
    parent[j.child] = static_cast<int>(i);
  }
  for (int b = 1; b < nb; ++b)
    if (parent[b] < 0) fail(g, "bodies[" + std::to_string(b) + "] (" + g.bodies[b].name + "): no parent joint");
  return parent;
}

inline void check_tree_reaches_ground(const GraphMechanism& g, const std::vector<int>& parent) {
  const int nb = static_cast<int>(g.bodies.size());
  for (int b = 1; b < nb; ++b) {
    int at = b, steps = 0;
    while (at != 0 && steps <= nb) {
      at = g.joints[parent[at]].parent;
      ++steps;
    }
    if (at != 0)
      fail(g, "bodies[" + std::to_string(b) + "] (" + g.bodies[b].name +
                  "): its parent joints form a cycle that never reaches the ground");
  }
}

}  // namespace graph_detail

// Throws InputError with a one-line message naming the field on: no ground,
// a body with no or two parent joints, a joint naming a missing body, a cycle
// in the tree, a non-unit axis, a negative mass, a cut naming a missing body.
inline void validate(const GraphMechanism& g) {
  using graph_detail::fail;
  if (g.bodies.empty()) fail(g, "bodies: empty (bodies[0] must be the ground)");
  for (size_t b = 1; b < g.bodies.size(); ++b)
    if (!(g.bodies[b].mass >= 0.0))
      fail(g, "bodies[" + std::to_string(b) + "] (" + g.bodies[b].name + ").mass: negative");
  for (size_t i = 0; i < g.joints.size(); ++i)
    if (!(std::abs(g.joints[i].axis.norm() - 1.0) < 1e-9))
      fail(g, graph_detail::joint_field(g, i) + ".axis: not a unit vector");
  const std::vector<int> parent = graph_detail::parent_joints(g);
  graph_detail::check_tree_reaches_ground(g, parent);
  const int nb = static_cast<int>(g.bodies.size());
  for (size_t c = 0; c < g.cuts.size(); ++c) {
    const GraphCut& cut = g.cuts[c];
    const std::string f = "cuts[" + std::to_string(c) + "] (" + cut.name + ")";
    if (cut.body_a < 0 || cut.body_a >= nb) fail(g, f + ".body_a: no body " + std::to_string(cut.body_a));
    if (cut.body_b < 0 || cut.body_b >= nb) fail(g, f + ".body_b: no body " + std::to_string(cut.body_b));
    if (cut.body_a == cut.body_b) fail(g, f + ": body_a and body_b are the same body");
  }
}

}  // namespace loopsim
