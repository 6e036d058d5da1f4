// Two families of graph mechanisms built in code, for measuring how the
// general path's cost grows with the loops (loopsim bench --scaling, the
// microbenchmark) and for the tests:
//
//   four_bar_ladder(k), k >= 1: a planar ladder of k four-bar loops. Two
//     columns of links (height 0.25 m, 0.3 m apart) stacked from the ground,
//     and at every level a rung hanging from the left column's top whose
//     right end is pinned to the right column's top (a revolute cut). Every
//     level adds three joints and two independent closure rows: k loops, k
//     degrees of freedom, none actuated. four_bar_ladder_home: every loop a
//     rectangle (closed exactly).
//
//   ups_platform(N), N >= 3: a platform carried by N legs of the Stewart
//     platform's kind (6-UPS for N = 6): each leg a universal joint on the
//     base (u1 about x, u2 about the turned y), a slider along the leg (the
//     actuated joint, its coordinate the leg length) and a spherical joint
//     at the platform (s1, s2, s3 about x, y, z). Base anchors on a circle of
//     radius 1 m, platform anchors on one of 0.5 m at 1 m height, turned by
//     pi / N against them, so every leg leans. In the chain format
//     (MechanismDesc, fully parallel for N = 6 only); as a graph
//     (graph_from_chains): 6N joints, the platform carried by leg 0 and each
//     other leg welded to it, so N - 1 loops of 6 rows each, 6 degrees of
//     freedom for every N. ups_platform_home: the closed joint coordinates
//     at the platform's home pose (level, at 1 m), in closed form.
//
// GraphFamilyMember adds what a timing needs to keep it moving and bounded:
// gravity, a start rate of every independent coordinate and joint springs to
// the home pose (efforts tau_j = -stiffness_j (q_j - home_j) on every tree
// joint; the ladder needs none, it sways under gravity).
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "sim/model/graph_from_chains.hpp"
#include "sim/model/graph_mechanism.hpp"
#include "sim/model/mechanism.hpp"

namespace loopsim {

inline GraphMechanism four_bar_ladder(int k) {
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
inline Eigen::VectorXd four_bar_ladder_home(int k) {
  Eigen::VectorXd q(3 * k);
  for (int i = 0; i < k; ++i) {
    q[3 * i] = q[3 * i + 1] = i == 0 ? M_PI / 2 : 0.0;
    q[3 * i + 2] = -M_PI / 2;
  }
  return q;
}

namespace graph_detail {

constexpr double kUpsBase = 1.0, kUpsPlatform = 0.5, kUpsHeight = 1.0;

inline Eigen::Vector3d ups_base_anchor(int i, int legs) {
  const double a = 2.0 * M_PI * i / legs;
  return Eigen::Vector3d(kUpsBase * std::cos(a), kUpsBase * std::sin(a), 0.0);
}

// In the platform frame: at the base anchor's angle turned by +-25 degrees,
// alternating, so that no affine map takes the base anchors onto the platform
// anchors (which would make the legs' lengths leave the platform free
// everywhere: an architecture singularity).
inline Eigen::Vector3d ups_platform_anchor(int i, int legs) {
  const double a = 2.0 * M_PI * i / legs + (i % 2 == 0 ? 1.0 : -1.0) * (25.0 * M_PI / 180.0);
  return Eigen::Vector3d(kUpsPlatform * std::cos(a), kUpsPlatform * std::sin(a), 0.0);
}

// Leg i's six joint coordinates with the platform at its home pose:
// R_x(u1) R_y(u2) e_z along the leg, the slider its length, and the
// spherical joint's x-y-z angles undoing the leg's turn (the platform level).
inline Eigen::Matrix<double, 6, 1> ups_leg_home(int i, int legs) {
  const Eigen::Vector3d top = Eigen::Vector3d(0, 0, kUpsHeight) + ups_platform_anchor(i, legs);
  const Eigen::Vector3d leg = top - ups_base_anchor(i, legs);
  const Eigen::Vector3d u = leg.normalized();
  const double u2 = std::asin(u.x()), u1 = std::atan2(-u.y(), u.z());
  const Eigen::Matrix3d R_leg =
      (Eigen::AngleAxisd(u1, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(u2, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Matrix3d S = R_leg.transpose();  // = R_x(s1) R_y(s2) R_z(s3)
  const double s2 = std::asin(S(0, 2)), s1 = std::atan2(-S(1, 2), S(2, 2)), s3 = std::atan2(-S(0, 1), S(0, 0));
  Eigen::Matrix<double, 6, 1> q;
  q << u1, u2, leg.norm(), s1, s2, s3;
  return q;
}

}  // namespace graph_detail

inline MechanismDesc ups_platform(int legs) {
  using graph_detail::ups_leg_home;
  MechanismDesc m;
  m.name = "ups-platform-" + std::to_string(legs);
  m.task = TaskSpace::Spatial;
  m.home.p = Eigen::Vector3d(0, 0, graph_detail::kUpsHeight);
  m.platform.name = "platform";
  m.platform.mass = 10.0;
  m.platform.inertia = Eigen::Vector3d(0.627083, 0.627083, 1.25).asDiagonal();
  const char* names[] = {"u1", "u2", "slider", "s1", "s2", "s3"};
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  for (int i = 0; i < legs; ++i) {
    ChainDesc c;
    c.name = "leg" + std::to_string(i);
    const Eigen::Matrix<double, 6, 1> seed = ups_leg_home(i, legs);
    for (int j = 0; j < 6; ++j) {
      JointDesc jd;
      jd.name = names[j];
      jd.type = j == 2 ? JointType::Prismatic : JointType::Revolute;
      jd.axis = axes[j];
      jd.actuated = j == 2;
      jd.seed = seed[j];
      if (j == 0) jd.origin.p = graph_detail::ups_base_anchor(i, legs);
      c.joints.push_back(jd);
    }
    c.platform_frame.p = -graph_detail::ups_platform_anchor(i, legs);
    BodyDesc lower, upper;  // the Stewart platform's legs: a cylinder on the U joint, a rod on the slider
    lower.name = c.name + ".lower";
    lower.link = 1;
    lower.mass = 1.5;
    lower.com = Eigen::Vector3d(0, 0, 0.35);
    lower.inertia = Eigen::Vector3d(0.06125, 0.06125, 0.000675).asDiagonal();
    upper.name = c.name + ".upper";
    upper.link = 2;
    upper.mass = 0.5;
    upper.com = Eigen::Vector3d(0, 0, -0.35);
    upper.inertia = Eigen::Vector3d(0.0204167, 0.0204167, 0.0001).asDiagonal();
    c.bodies = {lower, upper};
    m.chains.push_back(c);
  }
  return m;
}

// The tree coordinates of graph_from_chains(ups_platform(legs)) at home (chain-major).
inline Eigen::VectorXd ups_platform_home(int legs) {
  Eigen::VectorXd q(6 * legs);
  for (int i = 0; i < legs; ++i) q.segment<6>(6 * i) = graph_detail::ups_leg_home(i, legs);
  return q;
}

struct GraphFamilyMember {
  GraphMechanism mechanism;
  Eigen::VectorXd home;       // closed
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double rate = 0.0;          // every independent coordinate's rate at the start, rad/s or m/s
  Eigen::VectorXd stiffness;  // per tree joint, N m/rad or N/m (0: no spring)
};

// The ladder under gravity along -y, swaying from rates of 0.3 rad/s.
inline GraphFamilyMember four_bar_ladder_member(int k) {
  GraphFamilyMember f;
  f.mechanism = four_bar_ladder(k);
  f.home = four_bar_ladder_home(k);
  f.gravity = Eigen::Vector3d(0, -9.81, 0);
  f.rate = 0.3;
  f.stiffness = Eigen::VectorXd::Zero(3 * k);
  return f;
}

// The platform under gravity along -z, every slider on a spring of 5000 N/m
// and every turning joint on one of 200 N m/rad, from rates of 0.1 (rad/s,
// m/s): it oscillates about a pose a little below home.
inline GraphFamilyMember ups_platform_member(int legs) {
  GraphFamilyMember f;
  f.mechanism = graph_from_chains(ups_platform(legs));
  f.home = ups_platform_home(legs);
  f.gravity = Eigen::Vector3d(0, 0, -9.81);
  f.rate = 0.1;
  f.stiffness.resize(6 * legs);
  for (int j = 0; j < 6 * legs; ++j) f.stiffness[j] = j % 6 == 2 ? 5000.0 : 200.0;
  return f;
}

}  // namespace loopsim
