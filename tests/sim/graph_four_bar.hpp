// A planar crank-rocker four-bar as a graph mechanism, built in code for the
// graph tests: ground 0.4 m (pivots O2 = 0 and O4 = (0.4, 0)), crank 0.1,
// coupler 0.35, rocker 0.3, all axes z, the crank actuated. Three ways to cut
// its loop:
//   Planar3 / Weld: the tree ground-crank-coupler-rocker, and a massless stub
//     turning about O4; the rocker's end is welded to the stub in the plane
//     (Planar3, 3 rows) or fully (Weld, 6 rows of which 3 are independent).
//     Coordinates: crank, coupler (relative), rocker (relative), stub (absolute).
//   Point: two branches ground-crank-coupler and ground-rocker pinned at the
//     coupler's end (3 rows, the out-of-plane one redundant).
//     Coordinates: crank, coupler (relative), rocker (absolute, from O4).
#pragma once

#include <cmath>
#include <stdexcept>

#include "sim/algorithm/graph_dynamics.hpp"

namespace loopsim::test {

enum class FourBarCut { Planar3, Weld, Point };

constexpr double kGround = 0.4, kCrank = 0.1, kCoupler = 0.35, kRocker = 0.3;

inline Pose at(double x, double y = 0.0) {
  Pose p;
  p.p = Eigen::Vector3d(x, y, 0.0);
  return p;
}

// A rod along x of the body frame: axial and transverse moments, about its COM.
inline GraphBody rod(const std::string& name, double mass, double length, const Eigen::Vector3d& com) {
  GraphBody b;
  b.name = name;
  b.mass = mass;
  b.com = com;
  const double t = mass * length * length / 12.0;
  b.inertia = Eigen::Vector3d(2.5e-5 * mass, t, t).asDiagonal();
  return b;
}

inline GraphJoint revolute(const std::string& name, int parent, int child, const Pose& origin, bool actuated = false) {
  GraphJoint j;
  j.name = name;
  j.parent = parent;
  j.child = child;
  j.origin = origin;
  j.actuated = actuated;
  return j;
}

inline GraphMechanism four_bar(FourBarCut cut) {
  GraphMechanism g;
  g.name = "four-bar";
  g.bodies.push_back(GraphBody{"ground", 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  g.bodies.push_back(rod("crank", 1.0, kCrank, Eigen::Vector3d(0.05, 0.0, 0.0)));
  g.bodies.push_back(rod("coupler", 1.2, kCoupler, Eigen::Vector3d(0.175, 0.02, 0.0)));
  g.bodies.push_back(rod("rocker", 0.9, kRocker, Eigen::Vector3d(0.15, 0.0, 0.0)));
  g.joints.push_back(revolute("crank", 0, 1, at(0.0), true));
  g.joints.push_back(revolute("coupler", 1, 2, at(kCrank)));
  GraphCut c;
  if (cut == FourBarCut::Point) {
    g.joints.push_back(revolute("rocker", 0, 3, at(kGround)));
    c = GraphCut{"pin", CutKind::Point, 2, 3, at(kCoupler), at(kRocker)};
  } else {
    g.bodies.push_back(GraphBody{"stub", 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
    g.joints.push_back(revolute("rocker", 2, 3, at(kCoupler)));
    g.joints.push_back(revolute("stub", 0, 4, at(kGround)));
    c = GraphCut{"weld", cut == FourBarCut::Weld ? CutKind::Weld : CutKind::Planar3, 4, 3, Pose{}, at(kRocker)};
  }
  g.cuts.push_back(c);
  return g;
}

// The closed state at crank angle t (open branch, coupler's end above the
// line from the crank's end to O4), by intersecting two circles.
inline Eigen::VectorXd four_bar_state(FourBarCut cut, double t) {
  const Eigen::Vector2d A(kCrank * std::cos(t), kCrank * std::sin(t)), O4(kGround, 0.0);
  const Eigen::Vector2d e = O4 - A;
  const double D = e.norm();
  const double a = (kCoupler * kCoupler - kRocker * kRocker + D * D) / (2.0 * D);
  const double h = std::sqrt(kCoupler * kCoupler - a * a);
  const Eigen::Vector2d B = A + a * e / D + h * Eigen::Vector2d(-e.y(), e.x()) / D;
  const double coupler = std::atan2(B.y() - A.y(), B.x() - A.x());
  if (cut == FourBarCut::Point) {
    Eigen::VectorXd q(3);
    q << t, coupler - t, std::atan2(B.y() - O4.y(), B.x() - O4.x());
    return q;
  }
  const double rocker = std::atan2(O4.y() - B.y(), O4.x() - B.x());
  Eigen::VectorXd q(4);
  q << t, coupler - t, rocker - coupler, rocker;
  return q;
}

// The Planar3/Weld coordinates of a Point-cut state and rates (same motion).
inline Eigen::VectorXd stub_from_pin(const Eigen::VectorXd& q) {
  const double rocker = q[2] + M_PI;  // the rocker's frame turned: x from B to O4
  Eigen::VectorXd out(4);
  out << q[0], q[1], rocker - q[0] - q[1], rocker;
  return out;
}

}  // namespace loopsim::test
