// A planar ladder of k four-bar loops as a graph mechanism, for the tests and
// the benchmark of how the general path's cost grows with the loops: two
// columns of links (height 0.25 m, 0.3 m apart) stacked from the ground, and
// at every level a rung hanging from the left column's top whose right end is
// pinned to the right column's top (a revolute cut). Every level adds three
// joints and two independent closure rows: k loops, k degrees of freedom,
// none actuated. ladder_home: every loop a rectangle (closed exactly).
#pragma once

#include <cmath>
#include <string>

#include "sim/model/graph_mechanism.hpp"

namespace loopsim::test {

inline GraphMechanism ladder(int k) {
  constexpr double h = 0.25, w = 0.3, m = 0.5;
  auto link = [&](const std::string& name) {
    GraphBody b;
    b.name = name;
    b.mass = m;
    b.com = Eigen::Vector3d(0.5 * h, 0, 0);
    const double t = m * h * h / 12.0;
    b.inertia = Eigen::Vector3d(2.5e-5 * m, t, t).asDiagonal();
    return b;
  };
  GraphMechanism g;
  g.name = "ladder-" + std::to_string(k);
  g.bodies.push_back(GraphBody{"ground", 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  auto add = [&](const std::string& name, int parent, const Eigen::Vector3d& at) {
    g.bodies.push_back(link(name));
    GraphJoint j;
    j.name = name + ".pin";
    j.parent = parent;
    j.child = static_cast<int>(g.bodies.size()) - 1;
    j.origin.p = at;
    g.joints.push_back(j);
    return j.child;
  };
  int left = 0, right = 0;
  for (int i = 0; i < k; ++i) {
    const std::string n = std::to_string(i);
    const Eigen::Vector3d top(h, 0, 0);
    left = add("left" + n, left, i == 0 ? Eigen::Vector3d::Zero() : top);
    right = add("right" + n, right, i == 0 ? Eigen::Vector3d(w, 0, 0) : top);
    const int rung = add("rung" + n, left, top);
    GraphCut c;
    c.name = "rung" + n + ".end";
    c.kind = CutKind::Revolute;
    c.body_a = rung;
    c.frame_a.p = Eigen::Vector3d(w, 0, 0);
    c.body_b = right;
    c.frame_b.p = top;
    g.cuts.push_back(c);
  }
  return g;
}

// Columns up (the first level's joints at pi/2, the others 0), rungs across (-pi/2).
inline Eigen::VectorXd ladder_home(int k) {
  Eigen::VectorXd q(3 * k);
  for (int i = 0; i < k; ++i) {
    q[3 * i] = q[3 * i + 1] = i == 0 ? M_PI / 2 : 0.0;
    q[3 * i + 2] = -M_PI / 2;
  }
  return q;
}

}  // namespace loopsim::test
