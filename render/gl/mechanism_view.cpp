// MechanismView's sizing (mechanism_view.hpp): what is worked out once from
// the mechanism description (the scale, the bodies as drawn, the joint
// symbols and their sizes, the rails, the plates and the ground), and the
// model matrices of the unit primitives. The items of an instant are laid
// out in mechanism_items.cpp.
#include "render/gl/mechanism_view.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "render/gl/mechanism_parts.hpp"

namespace loopsim::render {
using namespace mechanism_detail;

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

MechanismView::MechanismView(const MechanismDesc& m) : desc_(m), n_(task_dim(m.task)) {
  planar_ = m.task == TaskSpace::Planar;
  up_ = planar_ ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  ground_n_ = Eigen::Vector3d::UnitZ();
  platform_com_ = m.platform.com;
  measure_base(m);
  const double r_min = min_link_radius();
  // bodies in snapshot order: a rod through the COM (or the visual's shape)
  for (size_t r = 0; r < m.chains.size(); ++r)
    for (const BodyDesc& bd : m.chains[r].bodies)
      bodies_.push_back(make_body(m.chains[r], static_cast<int>(r), bd, r_min));
  const double plate_r = make_platform(m, r_min);
  make_symbols(m);
  size_symbols(m, r_min, plate_r);
  // the base mounts: sized as the first symbol of each chain
  chain_radius_.assign(m.chains.size(), 0.01 * extent_);
  for (size_t k = 0; k < symbols_.size(); ++k)
    if (symbols_[k].first == 0) chain_radius_[symbols_[k].chain] = symbol_size_[k].r;
  const double r0 = chain_radius_[0];
  round_ = std::min(2.5 * r0, 0.2 * plate_r);
  make_rails(m);
  place_ground(m, r0);
}

// The base joints: their centre and spread set the scale of everything else.
void MechanismView::measure_base(const MechanismDesc& m) {
  centre_.setZero();
  for (const ChainDesc& c : m.chains) {
    base_points_.push_back(c.joints[0].origin.p);
    centre_ += c.joints[0].origin.p / static_cast<double>(m.chains.size());
  }
  extent_ = 0;
  for (const auto& p : base_points_) extent_ = std::max(extent_, (p - centre_).norm());
  if (!(extent_ > 0)) extent_ = 1.0;
  // the span: the base's diameter or a chain's reach from its base joint
  // (offsets, strokes and the attachment point), whichever is larger
  size_ = 2 * extent_;
  for (const ChainDesc& c : m.chains) {
    double reach = c.platform_frame.p.norm();
    for (size_t j = 1; j < c.joints.size(); ++j) reach += c.joints[j].origin.p.norm();
    for (const JointDesc& jd : c.joints)
      if (jd.type == JointType::Prismatic && jd.upper < 1e300) reach += std::max(std::abs(jd.upper), std::abs(jd.lower));
    size_ = std::max(size_, reach);
  }
}

// A body of chain `c` as drawn: a rod through the COM (or the visual's shape).
MechanismView::Body MechanismView::make_body(const ChainDesc& c, int chain, const BodyDesc& bd, double r_min) {
  Body b;
  b.chain = chain;
  b.link = bd.link;
  b.com = bd.com;
  b.shape = bd.visual.shape;
  b.colour = colour_of(bd.visual.colour);
  b.rod = false;
  for (int j = 0; j <= bd.link; ++j) b.rod = b.rod || c.joints[j].type == JointType::Prismatic;
  b.carriage = bd.link == 0 && c.joints[0].type == JointType::Prismatic && c.joints[0].actuated;
  // the default rod: origin -> twice the COM, or to the next joint when the COM sits at the origin
  Eigen::Vector3d tip = 2.0 * bd.com;
  if (tip.norm() < 1e-9 && bd.link + 1 < static_cast<int>(c.joints.size())) tip = c.joints[bd.link + 1].origin.p;
  const Eigen::Vector3d d = tip.norm() > 1e-12 ? Eigen::Vector3d(tip.normalized()) : Eigen::Vector3d::UnitX();
  const double r_inertia = std::sqrt(std::max(0.0, 2.0 * d.dot(bd.inertia * d) / bd.mass));
  const Visual& v = bd.visual;
  b.radius = std::max(v.radius.value_or(r_inertia), r_min);
  // the shape's frame: the visual's origin, or centred on the rod with z along it
  Pose F;
  F.p = v.origin ? v.origin->p : Eigen::Vector3d(0.5 * tip);
  if (v.origin) {
    F.R = v.origin->R;
  } else {
    const Eigen::Vector3d x = any_perpendicular(d);
    F.R << x, d.cross(x), d;
  }
  b.frame = F;
  const double len = v.length.value_or(v.origin ? tip.norm() : tip.norm());
  b.a = F.p - F.R.col(2) * 0.5 * len;
  b.b = F.p + F.R.col(2) * 0.5 * len;
  if (b.shape == VisualShape::Default && !v.origin && !v.length) {  // exactly the uniform rod
    b.a.setZero();
    b.b = tip;
  }
  b.half = v.size ? Eigen::Vector3d(0.5 * *v.size) : Eigen::Vector3d(b.radius, b.radius, 0.5 * len);
  switch (b.shape) {
    case VisualShape::Box: b.length = 2 * b.half.maxCoeff(); break;
    case VisualShape::Sphere: b.length = 2 * b.radius; break;
    case VisualShape::Capsule: b.length = (b.b - b.a).norm() + 2 * b.radius; break;
    default: b.length = (b.b - b.a).norm(); break;
  }
  if (b.shape == VisualShape::Default && b.length < 1e-9) b.shape = VisualShape::Sphere;  // a point mass
  return b;
}

// The platform plate through the attachment points, its thickness from the
// inertia of a disc; returns the plate's radius.
double MechanismView::make_platform(const MechanismDesc& m, double r_min) {
  std::vector<Eigen::Vector2d> attach;
  for (const ChainDesc& c : m.chains) {
    const Eigen::Vector3d a = -(c.platform_frame.R.transpose() * c.platform_frame.p);
    attach.emplace_back(a.x(), a.y());
  }
  platform_outline_ = convex_hull(attach);
  double plate_r = 0;
  for (const auto& q : platform_outline_) plate_r = std::max(plate_r, q.norm());
  {
    const Eigen::Matrix3d& I = m.platform.inertia;
    const double r2 = 2.0 * I(2, 2) / m.platform.mass;
    const double h2 = 12.0 * I(0, 0) / m.platform.mass - 3.0 * r2;
    const double disc_r = std::sqrt(std::max(r2, 0.0));
    plate_h_ = 0.5 * std::max(h2 > 0 ? std::sqrt(h2) : 0.0, 0.1 * disc_r);
    plate_h_ = std::max(plate_h_, r_min);
  }
  return plate_r;
}

// Joint symbols: runs of revolutes at one point are universal / spherical joints.
void MechanismView::make_symbols(const MechanismDesc& m) {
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
}

// The symbols' sizes, from the links on either side (the body carried before
// the first joint of the run and after its last; the platform after the last joint).
void MechanismView::size_symbols(const MechanismDesc& m, double r_min, double plate_r) {
  std::vector<double> chain_max(m.chains.size(), 0.0);
  for (const Body& b : bodies_) chain_max[b.chain] = std::max(chain_max[b.chain], b.radius);
  for (const JointSymbol& js : symbols_) {
    double r = 0, shortest = 1e300;
    for (const Body& b : bodies_)
      if (b.chain == js.chain && (b.link == js.first - 1 || b.link == js.first + js.count - 1)) {
        r = std::max(r, b.radius);
        shortest = std::min(shortest, b.length);
      }
    if (r == 0) r = chain_max[js.chain];
    if (r == 0) r = 0.01 * extent_;
    if (shortest < 1e300) r = std::min(r, kSymbolShare * shortest / kPinHalfLength);
    if (js.first + js.count == n_ && plate_r > 0) r = std::min(r, kPlatformShare * plate_r / kPinRadius);
    r = std::max(r, 0.5 * r_min);
    const JointDesc& jd = m.chains[js.chain].joints[js.first];
    const Visual& v = jd.visual;
    Symbol sz{r, 0.0, &v};
    if (v.radius) {  // the symbol's main radius: pin barrel, hub, ball, collar
      const double k = js.kind == JointKind::Revolute ? kPinRadius
                       : js.kind == JointKind::Universal ? kHubHalf
                       : js.kind == JointKind::Spherical ? kBallRadius : kCollarHalfWidth;
      sz.r = *v.radius / k;
    }
    sz.pin_half = v.length ? 0.5 * *v.length
                           : (js.kind == JointKind::Prismatic ? kCollarHalfLength : kPinHalfLength) * sz.r;
    symbol_size_.push_back(sz);
  }
}

// Rails: prismatic joints fixed to the base (or with a rail asked for) over
// their stroke; where each chain meets the base.
void MechanismView::make_rails(const MechanismDesc& m) {
  for (size_t k = 0; k < symbols_.size(); ++k) {
    const JointSymbol& js = symbols_[k];
    const JointDesc& jd = m.chains[js.chain].joints[js.first];
    mount_points_.push_back(jd.origin.p);
    if (js.first != 0) mount_points_.pop_back();
    if (js.kind != JointKind::Prismatic || js.first != 0 || !jd.rail.shown.value_or(true)) continue;
    const bool ranged = jd.lower > -1e300;
    const double lo = ranged ? jd.lower : jd.seed - 0.25 * size_, hi = ranged ? jd.upper : jd.seed + 0.25 * size_;
    const double c = jd.rail.centre.value_or(0.5 * (lo + hi));
    const double half = 0.5 * jd.rail.length.value_or(hi - lo) + symbol_size_[k].pin_half;  // the carriage stays on it
    const Eigen::Vector3d axis = jd.origin.R * jd.axis;
    Rail rail{jd.origin.p + axis * (c - half), jd.origin.p + axis * (c + half),
              jd.rail.radius.value_or(kRailHalfWidth * symbol_size_[k].r), colour_of(jd.rail.colour)};
    rails_.push_back(rail);
    mount_points_.back() = rail.a.dot(up_) <= rail.b.dot(up_) ? rail.a : rail.b;  // stands on its lower end
  }
}

// The ground and the base under the chains (r0: the first chain's mount radius).
void MechanismView::place_ground(const MechanismDesc& m, double r0) {
  if (planar_) {
    // a backdrop behind the pins, the base joints on pedestals joined by a ground frame
    double reach = kPinHalfLength * r0;
    for (size_t k = 0; k < symbols_.size(); ++k)
      if (symbols_[k].first == 0) reach = std::max(reach, symbols_[k].kind == JointKind::Prismatic
                                                              ? kCollarHalfWidth * symbol_size_[k].r
                                                              : symbol_size_[k].pin_half);
    ground_d_ = -(reach + 3.5 * r0);
    home_height_ = 0;
  } else {
    base_h_ = 0.0125 * extent_;
    double top = centre_.z() - 3.0 * r0;
    for (const Eigen::Vector3d& p : mount_points_) top = std::min(top, p.z() - 3.0 * r0);
    ground_d_ = top - 2 * base_h_;
    std::vector<Eigen::Vector2d> b2;
    for (const auto& p : mount_points_) b2.emplace_back(p.x() - centre_.x(), p.y() - centre_.y());
    base_outline_ = convex_hull(b2);
    base_model_ = affine(Eigen::Vector3d(1, 1, base_h_).asDiagonal(),
                         Eigen::Vector3d(centre_.x(), centre_.y(), top - base_h_));
    home_height_ = m.home.p.z() - centre_.z();
  }
}

}  // namespace loopsim::render
