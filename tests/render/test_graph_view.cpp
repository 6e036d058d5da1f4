// The drawing of a graph mechanism (render/gl/graph_view.hpp), on the CPU:
// its joint symbols sit where the kinematics puts the joints, its bodies reach
// what attaches to them, planar or spatial is read off the joint axes, and the
// ground stays behind the moving parts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "render/gl/camera.hpp"
#include "render/gl/graph_view.hpp"
#include "sim/algorithm/graph_kinematics.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim::render {
namespace {

constexpr double kPosTol = 1e-5;   // m: the model matrices are float
constexpr double kAxisTol = 1e-5;  // 1 - |cos| between two axes

std::string mechanism_path(const std::string& name) {
  return std::string(LOOPSIM_ASSETS) + "/mechanisms/" + name + ".json";
}

Pose pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) { return Pose{R, p}; }
Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

GraphBody body(const std::string& name, double mass, const Eigen::Vector3d& com, const Eigen::Vector3d& inertia) {
  GraphBody b;
  b.name = name;
  b.mass = mass;
  b.com = com;
  b.inertia = inertia.asDiagonal();
  return b;
}

GraphJoint joint(const std::string& name, JointType type, int parent, int child, const Pose& origin,
                 const Eigen::Vector3d& axis, bool actuated = false) {
  GraphJoint j;
  j.name = name;
  j.type = type;
  j.parent = parent;
  j.child = child;
  j.origin = origin;
  j.axis = axis.normalized();
  j.actuated = actuated;
  return j;
}

GraphCut cut(const std::string& name, CutKind kind, int a, const Pose& fa, int b, const Pose& fb) {
  GraphCut c;
  c.name = name;
  c.kind = kind;
  c.body_a = a;
  c.body_b = b;
  c.frame_a = fa;
  c.frame_b = fb;
  return c;
}

// A spatial mechanism with every joint and cut kind, joint frames turned
// (the drawing needs no closed loops: it draws the poses it is given): a
// slider on the ground carrying an arm, a universal joint of two revolutes
// through one point to a forearm, a tilting cylinder on the ground with a
// piston, and a cut of each kind.
GraphMechanism every_kind() {
  GraphMechanism g;
  g.name = "every-kind";
  g.bodies = {body("ground", 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
              body("slider", 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-3, 1e-3, 1e-3)),
              body("arm", 0.5, Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(1e-4, 4e-3, 4e-3)),
              body("cross", 0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
              body("forearm", 0.4, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(1e-4, 2e-3, 2e-3)),
              body("cylinder", 0.6, Eigen::Vector3d(0, 0, 0.15), Eigen::Vector3d(5e-3, 5e-3, 2e-4)),
              body("piston", 0.3, Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(1e-3, 1e-3, 5e-5))};
  g.joints = {
      joint("slide", JointType::Prismatic, 0, 1, pose({0, 0, 0.2}, rot(0.5, Eigen::Vector3d::UnitZ())), {1, 0, 0}, true),
      joint("shoulder", JointType::Revolute, 1, 2, pose({0, 0, 0.1}, rot(1.57, Eigen::Vector3d::UnitX())), {0, 0, 1}),
      joint("u.a", JointType::Revolute, 2, 3, pose({0.3, 0, 0}), {0, 0, 1}),
      joint("u.b", JointType::Revolute, 3, 4, pose({0, 0, 0}, rot(0.35, Eigen::Vector3d::UnitY())), {1, 0, 0}),
      joint("tilt", JointType::Revolute, 0, 5, pose({0.5, 0.3, 0}, rot(0.8, Eigen::Vector3d(1, 2, 3))), {1, 0, 0}, true),
      joint("stroke", JointType::Prismatic, 5, 6, pose({0, 0, 0.25}, rot(0.2, Eigen::Vector3d::UnitY())), {0, 0, 1})};
  g.cuts = {cut("ball", CutKind::Point, 4, pose({0.2, 0, 0}), 6, pose({0, 0, 0.2})),
            cut("hinge", CutKind::Revolute, 2, pose({0.1, 0, 0}, rot(0.5, Eigen::Vector3d::UnitX())), 5,
                pose({0, 0, 0.1})),
            cut("ujoint", CutKind::Universal, 6, pose({0, 0.05, 0.15}), 0,
                pose({0.2, -0.3, 0.4}, rot(1.57, Eigen::Vector3d::UnitY()))),
            cut("slot", CutKind::Prismatic, 5, pose({0, 0.05, 0.3}, rot(0.35, Eigen::Vector3d::UnitX())), 4,
                pose({0.15, 0, 0})),
            cut("plane", CutKind::Planar3, 1, pose({0.1, 0.1, 0}, rot(0.3, Eigen::Vector3d(1, 1, 0))), 2,
                pose({0.05, 0, 0})),
            cut("glue", CutKind::Weld, 2, pose({0.2, 0, 0}), 0, pose({0, 0, 0.5}))};
  return g;
}

// Where a joint symbol must be, from the kinematics alone: its centre, the
// axes a pin or cross there may lie along, the sliding axis of a collar, and
// whether the joint is actuated.
struct Expected {
  Eigen::Vector3d at;
  std::vector<Eigen::Vector3d> axes;
  Eigen::Vector3d slide = Eigen::Vector3d::Zero();
  bool actuated = false;
};

std::vector<Expected> expected_symbols(const GraphMechanism& g, const GraphData& d) {
  std::vector<Expected> e;
  for (const GraphJoint& j : g.joints) {
    const Eigen::Vector3d at = d.p[j.parent] + d.R[j.parent] * j.origin.p;
    const Eigen::Vector3d axis = d.R[j.parent] * j.origin.R * j.axis;
    Expected x{at, {}, Eigen::Vector3d::Zero(), j.actuated};
    if (j.type == JointType::Revolute) {
      x.axes.push_back(axis);
    } else {
      x.slide = axis;
      if (j.parent == 0) x.at = d.p[j.child];  // a carriage rides with its body
    }
    e.push_back(x);
  }
  for (const GraphCut& c : g.cuts) {
    FrameMotion a, b;
    frame_motion(d, c.body_a, c.frame_a, a);
    frame_motion(d, c.body_b, c.frame_b, b);
    Expected x{a.p, {}, Eigen::Vector3d::Zero(), false};
    switch (c.kind) {
      case CutKind::Revolute:
      case CutKind::Planar3: x.axes = {a.R.col(2)}; break;
      case CutKind::Universal: x.axes = {a.R.col(2), b.R.col(2)}; break;
      case CutKind::Prismatic:
        x.at = b.p;
        x.slide = a.R.col(2);
        break;
      default: break;
    }
    e.push_back(x);
  }
  return e;
}

bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return 1.0 - std::abs(a.normalized().dot(b.normalized())) < kAxisTol;
}

Eigen::Vector3d centre(const DrawItem& it) {
  Eigen::Vector3d c = it.model.col(3).head<3>().cast<double>();
  if (it.shape == Shape::Cylinder || it.shape == Shape::Cone) c += 0.5 * it.model.col(2).head<3>().cast<double>();
  return c;
}

// Every joint-coloured item sits at an expected symbol, along one of its
// axes, in its material; every expected symbol has an item.
void expect_symbols_at_joints(const GraphMechanism& g, const Eigen::VectorXd& q, const std::string& what) {
  const GraphView view(g, q);
  GraphData d = make_graph_data(g);
  graph_positions(g, d, q);
  std::vector<DrawItem> items;
  view.build(d, items);
  const std::vector<Expected> want = expected_symbols(g, d);
  std::vector<int> found(want.size(), 0);
  int joint_items = 0;
  for (const DrawItem& it : items) {
    if (it.material != Material::Joint && it.material != Material::Actuated) continue;
    ++joint_items;
    const Eigen::Vector3d c = centre(it);
    // the joints at this point (a universal joint's two revolutes share it)
    std::vector<Eigen::Vector3d> axes;
    Eigen::Vector3d slide = Eigen::Vector3d::Zero();
    bool any = false, actuated = false;
    for (size_t k = 0; k < want.size(); ++k) {
      if ((want[k].at - c).norm() > kPosTol) continue;
      any = true;
      ++found[k];
      actuated = actuated || want[k].actuated;
      axes.insert(axes.end(), want[k].axes.begin(), want[k].axes.end());
      if (want[k].slide.norm() > 0) slide = want[k].slide;
    }
    ASSERT_TRUE(any) << what << ": a joint symbol at " << c.transpose() << " where no joint is";
    EXPECT_EQ(it.material == Material::Actuated, actuated) << what << ": the material at " << c.transpose();
    if (it.shape == Shape::Cylinder) {
      const Eigen::Vector3d along = it.model.col(2).head<3>().cast<double>();
      bool ok = false;
      for (const Eigen::Vector3d& a : axes) ok = ok || parallel(a, along);
      EXPECT_TRUE(ok) << what << ": the pin at " << c.transpose() << " lies along " << along.normalized().transpose();
    }
    if (it.shape == Shape::Box && slide.norm() > 0) {
      EXPECT_TRUE(parallel(slide, it.model.col(0).head<3>().cast<double>()))
          << what << ": the collar at " << c.transpose() << " does not slide along its axis";
    }
  }
  for (size_t k = 0; k < want.size(); ++k)
    EXPECT_GT(found[k], 0) << what << ": nothing drawn at joint or cut " << k << " (" << want[k].at.transpose() << ")";
  EXPECT_GE(joint_items, static_cast<int>(want.size())) << what;
}

GraphFile example(const std::string& name) { return load_graph_file(mechanism_path(name)); }

// The closed start of a graph example (its joints' home guesses closed).
Eigen::VectorXd closed_home(const GraphFile& f) {
  GraphSimulator sim(f.mechanism, Eigen::Vector3d::Zero(), 1e-3, f.home);
  return sim.q();
}

TEST(GraphView, JointSymbolsSitWhereTheKinematicsPutsTheJoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (const char* name : {"four_bar", "five_bar"}) {
    const GraphFile f = example(name);
    expect_symbols_at_joints(f.mechanism, closed_home(f), std::string(name) + " at home");
  }
  const GraphMechanism g = every_kind();
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q(g.coordinates());
    for (int j = 0; j < q.size(); ++j) q[j] = trial == 0 ? 0.0 : u(rng);
    expect_symbols_at_joints(g, q, "every-kind, pose " + std::to_string(trial));
  }
}

TEST(GraphView, JointKindsAreThoseTheCutsClose) {
  const GraphView four(example("four_bar").mechanism, closed_home(example("four_bar")));
  ASSERT_EQ(four.joints().size(), 4u);  // three pins of the tree, the rocker pin that closes the loop
  int actuated = 0;
  for (const JointSymbol& s : four.joints()) {
    EXPECT_EQ(s.kind, JointKind::Revolute);
    actuated += s.actuated;
  }
  EXPECT_EQ(actuated, 1) << "the crank pin";
  const GraphMechanism g = every_kind();
  const GraphView all(g, Eigen::VectorXd::Zero(g.coordinates()));
  auto count = [&](JointKind k) {
    int n = 0;
    for (const JointSymbol& s : all.joints()) n += s.kind == k;
    return n;
  };
  // slide, stroke, slot; u.a + u.b as one, ujoint; ball; shoulder, tilt, hinge, plane (the weld is no joint)
  EXPECT_EQ(count(JointKind::Prismatic), 3);
  EXPECT_EQ(count(JointKind::Universal), 2);
  EXPECT_EQ(count(JointKind::Spherical), 1);
  EXPECT_EQ(count(JointKind::Revolute), 4);
  EXPECT_EQ(all.joints().size(), 10u);
}

// At a closed pose each body's rods end at every point where something
// attaches to it: the two bodies of a cut meet, the loop is seen closed.
TEST(GraphView, BodiesReachWhatAttachesToThem) {
  for (const char* name : {"four_bar", "five_bar"}) {
    const GraphFile f = example(name);
    const GraphMechanism& g = f.mechanism;
    const Eigen::VectorXd q = closed_home(f);
    const GraphView view(g, q);
    GraphData d = make_graph_data(g);
    graph_positions(g, d, q);
    std::vector<DrawItem> items;
    view.build(d, items);
    auto rod_from_to = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* radius) {
      for (const DrawItem& it : items) {
        if (it.shape != Shape::Cylinder || it.material != Material::Link) continue;
        const Eigen::Vector3d s = it.model.col(3).head<3>().cast<double>();
        const Eigen::Vector3d e = s + it.model.col(2).head<3>().cast<double>();
        if ((s - a).norm() < kPosTol && (e - b).norm() < kPosTol) {
          *radius = it.model.col(0).head<3>().cast<double>().norm();
          return true;
        }
      }
      return false;
    };
    for (size_t b = 1; b < g.bodies.size(); ++b) {
      std::vector<Eigen::Vector3d> ends;
      for (const GraphJoint& j : g.joints)
        if (j.parent == static_cast<int>(b)) ends.push_back(d.p[b] + d.R[b] * j.origin.p);
      for (const GraphCut& c : g.cuts) {
        if (c.body_a == static_cast<int>(b)) ends.push_back(d.p[b] + d.R[b] * c.frame_a.p);
        if (c.body_b == static_cast<int>(b)) ends.push_back(d.p[b] + d.R[b] * c.frame_b.p);
      }
      ASSERT_FALSE(ends.empty()) << name << ": " << g.bodies[b].name;
      for (const Eigen::Vector3d& e : ends) {
        double r = 0;
        EXPECT_TRUE(rod_from_to(d.p[b], e, &r)) << name << ": no rod of " << g.bodies[b].name << " to " << e.transpose();
        // a solid cylinder of the body's inertia about the rod, never thinner than the minimum
        const Eigen::Vector3d u = (d.R[b].transpose() * (e - d.p[b])).normalized();
        const double r_inertia = std::sqrt(2.0 * u.dot(g.bodies[b].inertia * u) / g.bodies[b].mass);
        EXPECT_NEAR(r, std::max(r_inertia, view.min_link_radius()), 1e-6) << name << ": " << g.bodies[b].name;
      }
    }
  }
}

TEST(GraphView, PlanarWhenEveryAxisIsAlongZ) {
  for (const char* name : {"four_bar", "five_bar"}) {
    const GraphFile f = example(name);
    const GraphView v(f.mechanism, closed_home(f));
    EXPECT_TRUE(v.planar()) << name;
    EXPECT_EQ(v.up(), Eigen::Vector3d::UnitY()) << name;
  }
  const GraphMechanism g = every_kind();
  EXPECT_FALSE(GraphView(g, Eigen::VectorXd::Zero(g.coordinates())).planar());
  // the four-bar stood up in the xz plane (its pins along y): planar in a plane the
  // planar camera does not look at, drawn as a spatial mechanism
  GraphFile f = example("four_bar");
  for (GraphJoint& j : f.mechanism.joints)
    if (j.parent == 0) {
      j.origin.R = rot(M_PI / 2, Eigen::Vector3d::UnitX());
      j.origin.p = j.origin.R * j.origin.p;
    }
  const GraphView stood(f.mechanism, closed_home(f));
  EXPECT_FALSE(stood.planar());
  EXPECT_EQ(stood.up(), Eigen::Vector3d::UnitZ());
}

// The ground is fixed and behind (planar) or below (spatial) every moving part.
TEST(GraphView, GroundStaysBehindTheMotion) {
  auto check = [](const GraphMechanism& g, const Eigen::VectorXd& q, const std::string& what) {
    const GraphView v(g, q);
    GraphData d = make_graph_data(g);
    graph_positions(g, d, q);
    std::vector<DrawItem> items, moving;
    v.build(d, items);
    int fixed = 0;
    for (const DrawItem& it : items) {
      if (it.fixed) {
        ++fixed;
        EXPECT_TRUE(it.material == Material::Base || it.material == Material::AxisX ||
                    it.material == Material::AxisY || it.material == Material::AxisZ)
            << what;
      } else {
        moving.push_back(it);
      }
    }
    EXPECT_GT(fixed, 0) << what << ": the ground is drawn";
    Eigen::AlignedBox3d box;
    extend_bounds(v, moving, box);
    EXPECT_GT(box.min().dot(v.ground_normal()), v.ground_offset()) << what;
  };
  for (const char* name : {"four_bar", "five_bar"}) {
    const GraphFile f = example(name);
    check(f.mechanism, closed_home(f), name);
  }
  const GraphMechanism g = every_kind();
  check(g, Eigen::VectorXd::Zero(g.coordinates()), "every-kind");
}

TEST(GraphView, WrongNumberOfCoordinatesIsInputError) {
  const GraphFile f = example("four_bar");
  EXPECT_THROW(GraphView(f.mechanism, Eigen::VectorXd::Zero(2)), InputError);
}

}  // namespace
}  // namespace loopsim::render
