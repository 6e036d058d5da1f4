#include "render/mechanism_view.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace loopsim::render {
namespace {

// Symbol sizes in units of the chain's reference radius (its first link's).
constexpr double kPinRadius = 2.2, kPinHalfLength = 2.5;          // revolute: a barrel along the axis
constexpr double kCrossRadius = 1.0, kCrossHalfLength = 2.6;      // universal: two crossed pins ...
constexpr double kHubHalf = 1.3;                                  // ... on a cubic hub
constexpr double kBallRadius = 1.8;                               // spherical: a ball
constexpr double kCollarHalfLength = 1.7, kCollarHalfWidth = 1.5; // prismatic: a square collar
constexpr double kMountHalfWidth = 1.4;                           // base pedestals

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& z) {
  const Eigen::Vector3d t = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (t - z * z.dot(t)).normalized();
}

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

Eigen::Matrix4f affine(const Eigen::Matrix3d& L, const Eigen::Vector3d& t) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = L;
  M.topRightCorner<3, 1>() = t;
  return M.cast<float>();
}

}  // namespace

void MechanismView::build_ghost(const Snapshot& s, std::vector<DrawItem>& out, std::vector<DrawItem>& scratch) const {
  build(s, scratch);
  const float g = static_cast<float>(kGhostGrowth);
  for (DrawItem it : scratch) {
    if (it.fixed || it.shape == Shape::Base) continue;  // the same in both worlds
    it.material = Material::Ghost;
    it.ghost = true;
    // unit primitives (meshes.hpp): cylinders and cones run along +z from z = 0,
    // the others are centred on their origin
    it.model.col(0).head<3>() *= g;
    it.model.col(1).head<3>() *= g;
    if (it.shape != Shape::Cylinder && it.shape != Shape::Cone) it.model.col(2).head<3>() *= g;
    out.push_back(it);
  }
}

Eigen::Matrix4f cylinder_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  const Eigen::Vector3d z = len > 0 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x = any_perpendicular(z), y = z.cross(x);
  Eigen::Matrix3d L;
  L << radius * x, radius * y, d;
  return affine(L, a);
}

Eigen::Matrix4f box_frame(const Eigen::Vector3d& centre, const Eigen::Vector3d& x_axis, const Eigen::Vector3d& y_hint,
                          double hx, double hy, double hz) {
  const Eigen::Vector3d x = x_axis.normalized();
  Eigen::Vector3d y = y_hint - x * x.dot(y_hint);
  y = y.norm() > 1e-9 ? Eigen::Vector3d(y.normalized()) : any_perpendicular(x);
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d L;
  L << hx * x, hy * y, hz * z;
  return affine(L, centre);
}

Eigen::Matrix4f sphere_at(const Eigen::Vector3d& centre, double radius) {
  return affine(radius * Eigen::Matrix3d::Identity(), centre);
}

MechanismView::MechanismView(const MechanismDesc& m)
    : desc_(m), planar_(m.task == TaskSpace::Planar), n_(task_dim(m.task)) {
  up_ = planar_ ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  ground_n_ = Eigen::Vector3d::UnitZ();
  platform_com_ = m.platform.com;

  // bodies in snapshot order, their rod radius from the axial inertia
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    for (const BodyDesc& b : c.bodies) {
      Body v;
      v.chain = static_cast<int>(r);
      v.link = b.link;
      v.com = b.com;
      const Eigen::Vector3d d = b.com.norm() > 1e-12 ? Eigen::Vector3d(b.com.normalized()) : Eigen::Vector3d::UnitX();
      v.radius = std::sqrt(std::max(0.0, 2.0 * d.dot(b.inertia * d) / b.mass));
      v.rod = false;
      for (int j = 0; j <= b.link; ++j) v.rod = v.rod || c.joints[j].type == JointType::Prismatic;
      bodies_.push_back(v);
    }
  }

  // base joints: their centre and spread set the scale of everything else
  centre_.setZero();
  for (const ChainDesc& c : m.chains) {
    base_points_.push_back(c.joints[0].origin.p);
    centre_ += c.joints[0].origin.p / static_cast<double>(m.chains.size());
  }
  extent_ = 0;
  for (const auto& p : base_points_) extent_ = std::max(extent_, (p - centre_).norm());
  if (!(extent_ > 0)) extent_ = 1.0;
  for (size_t r = 0; r < m.chains.size(); ++r) {
    double rr = 0;
    for (const Body& b : bodies_)
      if (b.chain == static_cast<int>(r)) { rr = b.radius; break; }
    chain_radius_.push_back(std::max(rr, 0.01 * extent_));
  }
  const double r0 = chain_radius_[0];

  // joint symbols: runs of revolutes at one point are universal / spherical joints
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    for (int j = 0; j < n_;) {
      JointSymbol s{JointKind::Prismatic, static_cast<int>(r), j, 1, c.joints[j].actuated};
      if (c.joints[j].type == JointType::Revolute) {
        while (j + s.count < n_ && c.joints[j + s.count].type == JointType::Revolute &&
               c.joints[j + s.count].origin.p.norm() < 1e-12) {
          s.actuated = s.actuated || c.joints[j + s.count].actuated;
          ++s.count;
        }
        s.kind = s.count == 1 ? JointKind::Revolute : s.count == 2 ? JointKind::Universal : JointKind::Spherical;
      }
      symbols_.push_back(s);
      j += s.count;
    }
  }

  // platform plate through the attachment points; thickness from the inertia of a disc
  std::vector<Eigen::Vector2d> attach;
  for (const ChainDesc& c : m.chains) {
    const Eigen::Vector3d a = -(c.platform_frame.R.transpose() * c.platform_frame.p);
    attach.emplace_back(a.x(), a.y());
  }
  platform_outline_ = convex_hull(attach);
  {
    const Eigen::Matrix3d& I = m.platform.inertia;
    const double r2 = 2.0 * I(2, 2) / m.platform.mass;
    const double h2 = 12.0 * I(0, 0) / m.platform.mass - 3.0 * r2;
    const double plate_r = std::sqrt(std::max(r2, 0.0));
    plate_h_ = 0.5 * std::max(h2 > 0 ? std::sqrt(h2) : 0.0, 0.1 * plate_r);
  }
  round_ = 2.5 * r0;

  if (planar_) {
    // a backdrop behind the pins, the base joints on pedestals joined by a ground frame
    ground_d_ = -(kPinHalfLength + 3.5) * r0;
    home_height_ = 0;
  } else {
    base_h_ = 0.0125 * extent_;
    const double top = centre_.z() - 3.0 * r0;
    ground_d_ = top - 2 * base_h_;
    std::vector<Eigen::Vector2d> b2;
    for (const auto& p : base_points_) b2.emplace_back(p.x() - centre_.x(), p.y() - centre_.y());
    base_outline_ = convex_hull(b2);
    base_model_ = affine(Eigen::Vector3d(1, 1, base_h_).asDiagonal(),
                         Eigen::Vector3d(centre_.x(), centre_.y(), top - base_h_));
    home_height_ = m.home.p.z() - centre_.z();
  }
}

bool MechanismView::has_kind(JointKind k) const {
  return std::any_of(symbols_.begin(), symbols_.end(), [k](const JointSymbol& s) { return s.kind == k; });
}

void MechanismView::build(const Snapshot& s, std::vector<DrawItem>& out) const {
  out.clear();
  // platform
  const Eigen::Matrix3d R_P = s.bodies[0].q.toRotationMatrix();
  const Eigen::Vector3d o_P = s.bodies[0].x - R_P * platform_com_;
  out.push_back({Shape::Platform, Material::Platform, affine(R_P * Eigen::Vector3d(1, 1, plate_h_).asDiagonal(), o_P)});

  // links
  std::vector<Eigen::Vector3d> link_end(bodies_.size());
  for (size_t k = 0; k < bodies_.size(); ++k) {
    const Body& b = bodies_[k];
    const BodyState& bs = s.bodies[k + 1];
    const Eigen::Vector3d arm = bs.q * b.com;
    const Eigen::Vector3d o = bs.x - arm;
    link_end[k] = bs.x + arm;
    out.push_back({Shape::Cylinder, b.rod ? Material::Rod : Material::Link, cylinder_between(o, link_end[k], b.radius)});
  }

  // joints
  for (const JointSymbol& js : symbols_) {
    const double r = chain_radius_[js.chain];
    const JointState& j0 = s.joints[js.chain * n_ + js.first];
    const Material mat = js.actuated ? Material::Actuated : Material::Joint;
    const Eigen::Vector3d& p = j0.p;
    switch (js.kind) {
      case JointKind::Revolute: {
        const Eigen::Vector3d h = j0.axis * kPinHalfLength * r;
        out.push_back({Shape::Cylinder, mat, cylinder_between(p - h, p + h, kPinRadius * r)});
        break;
      }
      case JointKind::Universal: {
        const Eigen::Vector3d& a1 = j0.axis;
        const Eigen::Vector3d& a2 = s.joints[js.chain * n_ + js.first + 1].axis;
        for (const Eigen::Vector3d* a : {&a1, &a2}) {
          const Eigen::Vector3d h = *a * kCrossHalfLength * r;
          out.push_back({Shape::Cylinder, mat, cylinder_between(p - h, p + h, kCrossRadius * r)});
        }
        out.push_back({Shape::Box, mat, box_frame(p, a1, a2, kHubHalf * r, kHubHalf * r, kHubHalf * r)});
        break;
      }
      case JointKind::Spherical:
        out.push_back({Shape::Sphere, mat, sphere_at(p, kBallRadius * r)});
        break;
      case JointKind::Prismatic: {
        // the collar sits at the mouth of the body before the slider, if there is one
        Eigen::Vector3d c = p;
        for (size_t k = 0; k < bodies_.size(); ++k)
          if (bodies_[k].chain == js.chain && bodies_[k].link == js.first - 1)
            c = link_end[k] - j0.axis * 0.6 * kCollarHalfLength * r;
        out.push_back({Shape::Box, mat,
                       box_frame(c, j0.axis, any_perpendicular(j0.axis), kCollarHalfLength * r, kCollarHalfWidth * r,
                                 kCollarHalfWidth * r)});
        break;
      }
    }
  }

  // base
  if (planar_) {
    // a ground block behind each base pin
    const double r = chain_radius_[0];
    const double back = ground_d_, front = -kPinHalfLength * r;
    for (const Eigen::Vector3d& a : base_points_) {
      const Eigen::Vector3d c(a.x(), a.y(), 0.5 * (back + front));
      out.push_back({Shape::Box, Material::Base,
                     box_frame(c, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 3.4 * r, 3.4 * r,
                               0.5 * (front - back)),
                     true});
    }
  } else {
    out.push_back({Shape::Base, Material::Base, base_model_, true});
    const double top = ground_d_ + 2 * base_h_;
    for (size_t r = 0; r < base_points_.size(); ++r) {
      const double rr = chain_radius_[r];
      const Eigen::Vector3d& b = base_points_[r];
      const double z1 = b.z() - kHubHalf * rr;
      const Eigen::Vector3d c(b.x(), b.y(), 0.5 * (top + z1));
      const Eigen::Vector3d radial(b.x() - centre_.x(), b.y() - centre_.y(), 0);
      out.push_back({Shape::Box, Material::Base,
                     box_frame(c, Eigen::Vector3d::UnitZ(), radial, 0.5 * (z1 - top), kMountHalfWidth * rr,
                               kMountHalfWidth * rr),
                     true});
    }
  }

  // frame triads: the platform's, and the world's at the base centre (spatial)
  auto triad = [&out](const Eigen::Vector3d& o, const Eigen::Matrix3d& R, double len, bool fixed) {
    const Material m[3] = {Material::AxisX, Material::AxisY, Material::AxisZ};
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d tip = o + R.col(i) * len;
      const Eigen::Vector3d neck = o + R.col(i) * 0.72 * len;
      out.push_back({Shape::Cylinder, m[i], cylinder_between(o, neck, 0.045 * len), fixed});
      out.push_back({Shape::Cone, m[i], cylinder_between(neck, tip, 0.11 * len), fixed});
    }
  };
  double plate_r = 0;
  for (const auto& q : platform_outline_) plate_r = std::max(plate_r, q.norm());
  triad(o_P + R_P.col(2) * plate_h_, R_P, 0.45 * plate_r, false);
  if (!planar_) triad(Eigen::Vector3d(centre_.x(), centre_.y(), ground_d_ + 2 * base_h_), Eigen::Matrix3d::Identity(),
                      0.3 * extent_, true);
}

}  // namespace loopsim::render
