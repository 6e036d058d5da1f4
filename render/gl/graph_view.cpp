// GraphView (graph_view.hpp): the sizes, symbols and ground worked out once
// at the start pose, and the items of an instant.
#include "render/gl/graph_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "render/gl/mechanism_parts.hpp"
#include "sim/algorithm/graph_kinematics.hpp"

namespace loopsim::render {
using namespace mechanism_detail;
namespace {

constexpr double kTiny = 1e-9;       // m: a point at a body's origin
constexpr double kAxisTol = 1e-9;    // |cos| from 0 or 1: along or across the world z axis
constexpr double kRodShare = 0.1;    // a body with several rods: radius at most this share of the longest
constexpr double kOverRod = 1.3;     // a symbol's main radius at least this times the rods it joins
constexpr double kSpanShare = 0.04;  // ... and at most this share of the mechanism's span, unless they need more
constexpr double kBlockHalf = 3.4;   // planar ground blocks, in units of the symbol's reference radius
constexpr double kFrameHalf = 1.4;   // the planar ground frame's bars, half width

double inertia_radius(const GraphBody& b, const Eigen::Vector3d& d) {
  if (!(b.mass > 0)) return 0.0;
  return std::sqrt(std::max(0.0, 2.0 * d.dot(b.inertia * d) / b.mass));
}

// Where a tree joint sits and its axis, world frame.
Eigen::Vector3d joint_point(const GraphJoint& j, const std::vector<Eigen::Matrix3d>& R,
                            const std::vector<Eigen::Vector3d>& p) {
  return p[j.parent] + R[j.parent] * j.origin.p;
}
Eigen::Vector3d joint_axis(const GraphJoint& j, const std::vector<Eigen::Matrix3d>& R) {
  return R[j.parent] * j.origin.R * j.axis;
}

}  // namespace

GraphView::GraphView(const GraphMechanism& g, const Eigen::VectorXd& q) : g_(g) {
  GraphData d = make_graph_data(g_);
  if (q.size() != g_.coordinates())
    throw InputError("graph mechanism '" + g_.name + "': " + std::to_string(q.size()) + " coordinates for " +
                     std::to_string(g_.coordinates()) + " joints");
  graph_positions(g_, d, q);

  // planar: every revolute axis along z, every sliding axis across it
  bool planar = false, spatial = false;
  auto revolute_axis = [&](const Eigen::Vector3d& a) {
    if (std::abs(std::abs(a.z()) - 1.0) < kAxisTol) planar = true;
    else spatial = true;
  };
  auto sliding_axis = [&](const Eigen::Vector3d& a) { spatial = spatial || std::abs(a.z()) > kAxisTol; };
  for (const GraphJoint& j : g_.joints) {
    if (j.type == JointType::Revolute) revolute_axis(joint_axis(j, d.R));
    else sliding_axis(joint_axis(j, d.R));
  }
  for (const GraphCut& c : g_.cuts) {
    const Eigen::Vector3d za = d.R[c.body_a] * c.frame_a.R.col(2);
    if (c.kind == CutKind::Revolute || c.kind == CutKind::Planar3) revolute_axis(za);
    if (c.kind == CutKind::Prismatic) sliding_axis(za);
    if (c.kind == CutKind::Universal) spatial = true;
  }
  planar_ = planar && !spatial;
  up_ = planar_ ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  ground_n_ = Eigen::Vector3d::UnitZ();

  // the scale: the box of the start pose's joints, body origins and attachments
  Eigen::AlignedBox3d box;
  for (int b = 0; b < d.nb; ++b) box.extend(d.p[b]);
  for (const GraphJoint& j : g_.joints) box.extend(joint_point(j, d.R, d.p));
  for (const GraphCut& c : g_.cuts) {
    box.extend(d.p[c.body_a] + d.R[c.body_a] * c.frame_a.p);
    box.extend(d.p[c.body_b] + d.R[c.body_b] * c.frame_b.p);
  }
  centre_ = box.center();
  size_ = std::max(box.diagonal().norm(), 1e-3);
  extent_ = 0.5 * size_;
  home_height_ = 0;
  const double r_min = min_link_radius();
  // the platform plate is never drawn; its mesh needs an outline
  platform_outline_ = {{-r_min, -r_min}, {r_min, -r_min}, {r_min, r_min}, {-r_min, r_min}};
  plate_h_ = r_min;

  make_bodies(d, r_min);
  make_symbols(d);
  size_symbols(r_min);
  make_ground(d);
}

void GraphView::make_bodies(const GraphData& home, double r_min) {
  const int nb = static_cast<int>(g_.bodies.size());
  bodies_.assign(nb, Body{});
  for (int b = 1; b < nb; ++b) {
    const GraphBody& gb = g_.bodies[b];
    std::vector<Eigen::Vector3d> tips;
    auto attach = [&](const Eigen::Vector3d& x) {
      if (x.norm() < kTiny) return;
      for (const Eigen::Vector3d& t : tips)
        if ((t - x).norm() < kTiny) return;
      tips.push_back(x);
    };
    for (const GraphJoint& j : g_.joints)
      if (j.parent == b) attach(j.origin.p);
    for (const GraphCut& c : g_.cuts) {
      if (c.body_a == b) attach(c.frame_a.p);
      if (c.body_b == b) attach(c.frame_b.p);
    }
    Body& B = bodies_[b];
    // A body whose attachments stop short of its centre of mass (none at all,
    // or a tail link such as a shin below its knee lever) also gets a uniform
    // rod through the COM, out to twice its distance.
    double reach = 0;
    for (const Eigen::Vector3d& t : tips) reach = std::max(reach, t.dot(gb.com.normalized()));
    if (gb.com.norm() >= kTiny && reach < gb.com.norm()) attach(2.0 * gb.com);
    double longest = 0;
    for (const Eigen::Vector3d& t : tips) longest = std::max(longest, t.norm());
    for (const Eigen::Vector3d& t : tips) {
      double r = inertia_radius(gb, t.normalized());
      if (tips.size() > 1) r = std::min(r, kRodShare * longest);
      r = std::max(r, r_min);
      B.rods.push_back({Eigen::Vector3d::Zero(), t, r});
      B.r_max = std::max(B.r_max, r);
    }
    B.length = longest;
    if (tips.empty() && gb.mass > 0) {  // a point mass: a ball of its inertia (2/5 m r^2)
      B.ball = std::max(std::sqrt(std::max(0.0, 2.5 * gb.inertia.trace() / 3.0 / gb.mass)), r_min);
      B.length = 2 * B.ball;
    }
    B.parent_joint = home.parent_joint[b];
    const GraphJoint& pj = g_.joints[B.parent_joint];
    B.piston = pj.type == JointType::Prismatic && pj.parent != 0;
    B.material = B.piston ? Material::Rod : Material::Link;
  }
}

void GraphView::make_symbols(const GraphData& home) {
  const int n = g_.coordinates();
  std::vector<std::vector<int>> children(g_.bodies.size());
  std::vector<int> cuts_on(g_.bodies.size(), 0);
  for (int j = 0; j < n; ++j) children[g_.joints[j].parent].push_back(j);
  for (const GraphCut& c : g_.cuts) {
    ++cuts_on[c.body_a];
    ++cuts_on[c.body_b];
  }
  std::vector<bool> taken(n, false);
  for (int j : home.order) {
    if (taken[j]) continue;
    const GraphJoint& gj = g_.joints[j];
    Symbol s;
    s.joint = s.last = j;
    s.actuated = gj.actuated;
    JointKind kind = JointKind::Prismatic;
    int count = 1;
    if (gj.type == JointType::Prismatic) {
      s.look = gj.parent == 0 ? Look::Carriage : Look::Collar;
    } else {
      // revolutes through one point, joined by bare links: a cross or a ball
      while (count < 3) {
        const int c = g_.joints[s.last].child;
        const Body& link = bodies_[c];
        if (children[c].size() != 1 || cuts_on[c] != 0 || !link.rods.empty() || link.ball > 0) break;
        const GraphJoint& next = g_.joints[children[c][0]];
        if (next.type != JointType::Revolute || next.origin.p.norm() >= kTiny) break;
        const Eigen::Vector3d a0 = joint_axis(g_.joints[s.last], home.R), a1 = joint_axis(next, home.R);
        if (std::abs(std::abs(a0.dot(a1)) - 1.0) < 1e-6) break;  // parallel: two pins in one
        if (count == 1) s.joint2 = children[c][0];
        s.last = children[c][0];
        taken[s.last] = true;
        s.actuated = s.actuated || next.actuated;
        ++count;
      }
      s.look = count == 1 ? Look::Pin : count == 2 ? Look::Cross : Look::Ball;
      kind = count == 1 ? JointKind::Revolute : count == 2 ? JointKind::Universal : JointKind::Spherical;
    }
    drawn_.push_back(s);
    symbols_.push_back({kind, -1, j, count, s.actuated});
  }
  for (size_t c = 0; c < g_.cuts.size(); ++c) {
    Symbol s;
    s.cut = static_cast<int>(c);
    JointKind kind = JointKind::Revolute;
    switch (g_.cuts[c].kind) {
      case CutKind::Point: s.look = Look::Ball; kind = JointKind::Spherical; break;
      case CutKind::Revolute:
      case CutKind::Planar3: s.look = Look::Pin; break;
      case CutKind::Universal: s.look = Look::Cross; kind = JointKind::Universal; break;
      case CutKind::Prismatic: s.look = Look::Collar; kind = JointKind::Prismatic; break;
      case CutKind::Weld: s.look = Look::Block; break;
    }
    drawn_.push_back(s);
    if (s.look != Look::Block) symbols_.push_back({kind, -1, n + static_cast<int>(c), 1, false});
  }
}

// From the bodies either side: the thicker one's radius, at most a share of
// the shorter one's length and of the span (a pin of a chunky link would hide
// it), and the main part wider than both.
void GraphView::size_symbols(double r_min) {
  for (Symbol& s : drawn_) {
    int side[2];
    if (s.cut >= 0) {
      side[0] = g_.cuts[s.cut].body_a;
      side[1] = g_.cuts[s.cut].body_b;
    } else {
      side[0] = g_.joints[s.joint].parent;
      side[1] = g_.joints[s.last].child;
    }
    double r_nb = 0, shortest = std::numeric_limits<double>::infinity();
    for (int b : side) {  // a ball body (a point mass) counts as thick as the ball
      if (b == 0 || (bodies_[b].rods.empty() && bodies_[b].ball == 0)) continue;
      r_nb = std::max({r_nb, bodies_[b].r_max, bodies_[b].ball});
      shortest = std::min(shortest, bodies_[b].length);
    }
    if (r_nb == 0) r_nb = r_min;
    double r = r_nb;
    if (std::isfinite(shortest)) r = std::min(r, kSymbolShare * shortest / kPinHalfLength);
    r = std::max(r, 0.5 * r_min);
    const double main = s.look == Look::Pin ? kPinRadius
                        : s.look == Look::Ball ? kBallRadius
                        : s.look == Look::Cross || s.look == Look::Block ? kHubHalf
                                                                         : kCollarHalfWidth;
    r = std::min(r, kSpanShare * size_ / main);
    s.r = std::max(r, kOverRod * r_nb / main);
    s.half = (s.look == Look::Collar || s.look == Look::Carriage ? kCollarHalfLength : kPinHalfLength) * s.r;
  }
}

// How far symbol s reaches from its centre along z, its axis (or a cross's
// first one) along `a`.
double GraphView::depth(const Symbol& s, const Eigen::Vector3d& a) const {
  const double along = std::abs(a.z()), across = std::sqrt(std::max(0.0, 1.0 - along * along));
  switch (s.look) {
    case Look::Pin: return along * s.half + across * kPinRadius * s.r;
    case Look::Collar:
    case Look::Carriage: return along * s.half + std::sqrt(2.0) * kCollarHalfWidth * s.r;
    case Look::Cross: return kCrossHalfLength * s.r;
    case Look::Ball: return kBallRadius * s.r;
    case Look::Block: return std::sqrt(3.0) * kHubHalf * s.r;
  }
  return 0;
}

// The ground at the start pose: what is fixed to it, on blocks behind the
// plane (planar) or on pedestals on a base plate on the floor (spatial).
void GraphView::make_ground(const GraphData& home) {
  const std::vector<Eigen::Matrix3d>& R = home.R;
  const std::vector<Eigen::Vector3d>& p = home.p;
  struct Mount {
    Eigen::Vector3d at;
    double r, back;  // reference radius; the least z of its symbol
  };
  std::vector<Mount> mounts;
  struct RailBar {
    Eigen::Vector3d a, b;
    double half_width;
  };
  std::vector<RailBar> rails;
  // the least z of the start pose's parts: the depth of a planar drawing, the height of a spatial one
  double low = std::numeric_limits<double>::infinity();
  for (size_t b = 1; b < bodies_.size(); ++b) {
    for (const Rod& rod : bodies_[b].rods)
      for (const Eigen::Vector3d& e : {rod.a, rod.b}) low = std::min(low, (p[b] + R[b] * e).z() - rod.radius);
    if (bodies_[b].ball > 0) low = std::min(low, (p[b] + R[b] * g_.bodies[b].com).z() - bodies_[b].ball);
  }
  for (const Symbol& s : drawn_) {
    Eigen::Vector3d c, a;
    bool on_ground = false;
    if (s.cut >= 0) {
      const GraphCut& cut = g_.cuts[s.cut];
      c = p[cut.body_a] + R[cut.body_a] * cut.frame_a.p;
      a = R[cut.body_a] * cut.frame_a.R.col(2);
      if (cut.body_b == 0) c = cut.frame_b.p;  // the ground's side
      on_ground = cut.body_a == 0 || cut.body_b == 0;
    } else {
      const GraphJoint& j = g_.joints[s.joint];
      c = joint_point(j, R, p);
      a = joint_axis(j, R);
      on_ground = j.parent == 0;
      if (s.look == Look::Carriage) {  // on a rail over the stroke about the start, which stands for its mount
        const double half = 0.25 * size_ + s.half;
        const Eigen::Vector3d m = p[j.child];
        rails.push_back({m - a * half, m + a * half, kRailHalfWidth * s.r});
        low = std::min(low, m.z() - depth(s, a));
        continue;
      }
    }
    const double back = c.z() - depth(s, a);
    low = std::min(low, back);
    if (on_ground) mounts.push_back({c, s.r, back});
  }
  const double r0 = mounts.empty() ? min_link_radius() : mounts.front().r;
  round_ = 0;
  auto fixed = [this](Shape shape, const Eigen::Matrix4f& m) { fixed_.push_back({shape, Material::Base, m, true}); };

  if (planar_) {
    ground_d_ = low - 3.5 * r0;
    const double back = ground_d_;
    for (const Mount& m : mounts) {
      const double front = m.back;
      if (!(front > back)) continue;
      fixed(Shape::Box, box_frame(Eigen::Vector3d(m.at.x(), m.at.y(), 0.5 * (back + front)), Eigen::Vector3d::UnitX(),
                                  Eigen::Vector3d::UnitY(), kBlockHalf * m.r, kBlockHalf * m.r, 0.5 * (front - back)));
    }
    for (const RailBar& rail : rails) {  // the rail, and a strip behind it
      const Eigen::Vector3d d = rail.b - rail.a, mid = 0.5 * (rail.a + rail.b);
      fixed(Shape::Box, box_frame(mid, d, Eigen::Vector3d::UnitZ(), 0.5 * d.norm(), rail.half_width, rail.half_width));
      const double front = mid.z() - rail.half_width;
      if (front > back)
        fixed(Shape::Box, box_frame(Eigen::Vector3d(mid.x(), mid.y(), 0.5 * (back + front)), d,
                                    Eigen::Vector3d::UnitZ().cross(d), 0.5 * d.norm(), 2.2 * rail.half_width,
                                    0.5 * (front - back)));
    }
    // the ground frame: bars joining the ground pins, behind them (their hull,
    // or one after another where they lie on a line)
    std::vector<Eigen::Vector2d> pts;
    for (const Mount& m : mounts) pts.emplace_back(m.at.x(), m.at.y());
    std::vector<Eigen::Vector2d> ring = convex_hull(pts);
    const bool closed = ring.size() >= 3;
    double front_all = std::numeric_limits<double>::infinity();
    for (const Mount& m : mounts) front_all = std::min(front_all, m.back);
    if (ring.size() >= 2 && front_all > back) {
      const double depth = 0.5 * (front_all - back);
      for (size_t i = 0; i + (closed ? 0 : 1) < ring.size(); ++i) {
        const Eigen::Vector2d a = ring[i], b = ring[(i + 1) % ring.size()];
        const Eigen::Vector2d mid = 0.5 * (a + b), d = b - a;
        fixed(Shape::Box, box_frame(Eigen::Vector3d(mid.x(), mid.y(), back + depth), Eigen::Vector3d(d.x(), d.y(), 0),
                                    Eigen::Vector3d::UnitZ().cross(Eigen::Vector3d(d.x(), d.y(), 0)), 0.5 * d.norm(),
                                    kFrameHalf * r0, depth));
      }
    }
    return;
  }

  // spatial: a base plate on the floor under the ground joints, a pedestal under each
  base_h_ = 0.0125 * extent_;
  const double top = low - 3.0 * r0;
  ground_d_ = top - 2 * base_h_;
  for (const RailBar& rail : rails) {  // on a pedestal at its middle
    const Eigen::Vector3d d = rail.b - rail.a;
    fixed(Shape::Box, box_frame(0.5 * (rail.a + rail.b), d, any_perpendicular(d), 0.5 * d.norm(), rail.half_width,
                                rail.half_width));
    mounts.push_back({0.5 * (rail.a + rail.b), rail.half_width / kRailHalfWidth, 0});
  }
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Mount& m : mounts) c += m.at.head<2>() / static_cast<double>(mounts.size());
  std::vector<Eigen::Vector2d> corners;
  for (const Mount& m : mounts)
    for (int k = 0; k < 4; ++k) {
      const double w = 2.0 * kMountHalfWidth * m.r;
      corners.emplace_back(m.at.x() - c.x() + (k % 2 ? w : -w), m.at.y() - c.y() + (k / 2 ? w : -w));
    }
  for (const RailBar& rail : rails)  // the plate runs under the whole rail
    for (const Eigen::Vector3d& e : {rail.a, rail.b}) corners.emplace_back(e.x() - c.x(), e.y() - c.y());
  base_outline_ = convex_hull(corners);
  fixed(Shape::Base, affine(Eigen::Vector3d(1, 1, base_h_).asDiagonal(), Eigen::Vector3d(c.x(), c.y(), top - base_h_)));
  for (const Mount& m : mounts) {
    const double z1 = m.at.z() - kHubHalf * m.r;
    if (!(z1 > top + kTiny)) continue;
    fixed(Shape::Box, box_frame(Eigen::Vector3d(m.at.x(), m.at.y(), 0.5 * (top + z1)), Eigen::Vector3d::UnitZ(),
                                Eigen::Vector3d::UnitX(), 0.5 * (z1 - top), kMountHalfWidth * m.r,
                                kMountHalfWidth * m.r));
  }
  // the world frame's triad on the plate
  const Material axes[3] = {Material::AxisX, Material::AxisY, Material::AxisZ};
  const Eigen::Vector3d o(c.x(), c.y(), top);
  const double len = 0.3 * extent_;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d tip = o + Eigen::Vector3d::Unit(i) * len, neck = o + Eigen::Vector3d::Unit(i) * 0.72 * len;
    fixed_.push_back({Shape::Cylinder, axes[i], cylinder_between(o, neck, 0.045 * len), true});
    fixed_.push_back({Shape::Cone, axes[i], cylinder_between(neck, tip, 0.11 * len), true});
  }
}

void GraphView::build(const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Vector3d>& p,
                      std::vector<DrawItem>& out) const {
  out.clear();
  for (size_t b = 1; b < bodies_.size(); ++b) {
    const Body& B = bodies_[b];
    for (const Rod& rod : B.rods)
      out.push_back({Shape::Cylinder, B.material, cylinder_between(p[b] + R[b] * rod.a, p[b] + R[b] * rod.b, rod.radius)});
    if (B.ball > 0) out.push_back({Shape::Sphere, B.material, sphere_at(p[b] + R[b] * g_.bodies[b].com, B.ball)});
    if (B.piston) {  // from the collar on the body before it to its own origin
      const GraphJoint& j = g_.joints[B.parent_joint];
      const double r = B.r_max > 0 ? B.r_max : min_link_radius();
      out.push_back({Shape::Cylinder, Material::Rod, cylinder_between(joint_point(j, R, p), p[b], r)});
    }
  }
  for (const Symbol& s : drawn_) add_symbol(s, R, p, out);
  out.insert(out.end(), fixed_.begin(), fixed_.end());
}

void GraphView::add_symbol(const Symbol& s, const std::vector<Eigen::Matrix3d>& R,
                           const std::vector<Eigen::Vector3d>& p, std::vector<DrawItem>& out) const {
  const Material mat = s.actuated ? Material::Actuated : Material::Joint;
  const double r = s.r;
  Eigen::Vector3d c, a1, a2 = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();  // a weld's frame
  if (s.cut >= 0) {
    const GraphCut& cut = g_.cuts[s.cut];
    F = R[cut.body_a] * cut.frame_a.R;
    c = p[cut.body_a] + R[cut.body_a] * cut.frame_a.p;
    a1 = F.col(2);
    a2 = R[cut.body_b] * cut.frame_b.R.col(2);
    if (s.look == Look::Collar) {  // on body b, sliding along z_a; a guide from frame a to it
      const Eigen::Vector3d pb = p[cut.body_b] + R[cut.body_b] * cut.frame_b.p;
      if ((pb - c).norm() > kTiny)
        out.push_back({Shape::Cylinder, Material::Rod, cylinder_between(c, pb, kRailHalfWidth * r)});
      c = pb;
    }
  } else {
    const GraphJoint& j = g_.joints[s.joint];
    c = s.look == Look::Carriage ? p[j.child] : joint_point(j, R, p);
    a1 = joint_axis(j, R);
    if (s.joint2 >= 0) a2 = joint_axis(g_.joints[s.joint2], R);
  }
  switch (s.look) {
    case Look::Pin: out.push_back({Shape::Cylinder, mat, cylinder_between(c - a1 * s.half, c + a1 * s.half, kPinRadius * r)}); break;
    case Look::Cross:
      for (const Eigen::Vector3d* a : {&a1, &a2}) {
        const Eigen::Vector3d h = *a * kCrossHalfLength * r;
        out.push_back({Shape::Cylinder, mat, cylinder_between(c - h, c + h, kCrossRadius * r)});
      }
      out.push_back({Shape::Box, mat, box_frame(c, a1, a2, kHubHalf * r, kHubHalf * r, kHubHalf * r)});
      break;
    case Look::Ball: out.push_back({Shape::Sphere, mat, sphere_at(c, kBallRadius * r)}); break;
    case Look::Collar:
    case Look::Carriage:
      out.push_back({Shape::Box, mat,
                     box_frame(c, a1, any_perpendicular(a1), s.half, kCollarHalfWidth * r, kCollarHalfWidth * r)});
      break;
    case Look::Block:
      out.push_back({Shape::Box, mat, box_frame(c, F.col(0), F.col(1), kHubHalf * r, kHubHalf * r, kHubHalf * r)});
      break;
  }
}

void GraphView::build(const Eigen::VectorXd& q, GraphData& scratch, std::vector<DrawItem>& out) const {
  graph_positions(g_, scratch, q);
  build(scratch, out);
}

}  // namespace loopsim::render
