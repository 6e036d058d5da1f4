#include "render/gl/mechanism_view.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace loopsim::render {
namespace {

// Symbol sizes in units of the symbol's reference radius (the thicker of its
// neighbouring links').
constexpr double kPinRadius = 2.2, kPinHalfLength = 2.5;          // revolute: a barrel along the axis
constexpr double kCrossRadius = 1.0, kCrossHalfLength = 2.6;      // universal: two crossed pins ...
constexpr double kHubHalf = 1.3;                                  // ... on a cubic hub
constexpr double kBallRadius = 2.7;                               // spherical: a ball
constexpr double kCollarHalfLength = 1.7, kCollarHalfWidth = 1.5; // prismatic: a square collar
constexpr double kMountHalfWidth = 1.4;                           // base pedestals
constexpr double kRailHalfWidth = 0.7;                            // the rail of a prismatic joint on the base
// A symbol reaches at most this share of its shorter neighbouring link's
// length (its reference radius r at most kSymbolShare / kPinHalfLength of it),
// and of the platform's radius.
constexpr double kSymbolShare = 0.2, kPlatformShare = 0.15;

// The material's colour unless the visual gives one (sRGB; negative: none).
Eigen::Vector3f colour_of(const std::optional<Eigen::Vector3d>& c) {
  return c ? Eigen::Vector3f(c->cast<float>()) : Eigen::Vector3f::Constant(-1.0f);
}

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
    it.colour = Eigen::Vector3f::Constant(-1.0f);  // the ghost's own colour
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

  // base joints: their centre and spread set the scale of everything else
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
  const double r_min = min_link_radius();

  // bodies in snapshot order: a rod through the COM (or the visual's shape)
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    for (const BodyDesc& bd : c.bodies) {
      Body b;
      b.chain = static_cast<int>(r);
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
      bodies_.push_back(b);
    }
  }

  // platform plate through the attachment points; thickness from the inertia of a disc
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
  // their sizes, from the links on either side (the body carried before the
  // first joint of the run and after its last; the platform after the last joint)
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
  // the base mounts: sized as the first symbol of each chain
  chain_radius_.assign(m.chains.size(), 0.01 * extent_);
  for (size_t k = 0; k < symbols_.size(); ++k)
    if (symbols_[k].first == 0) chain_radius_[symbols_[k].chain] = symbol_size_[k].r;
  const double r0 = chain_radius_[0];
  round_ = std::min(2.5 * r0, 0.2 * plate_r);

  // rails: prismatic joints fixed to the base (or with a rail asked for) over their stroke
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

bool MechanismView::has_kind(JointKind k) const {
  return std::any_of(symbols_.begin(), symbols_.end(), [k](const JointSymbol& s) { return s.kind == k; });
}

// A visual's own shape (not Default) centred at c with its axis along R's z.
void MechanismView::add_shape(const Visual& v, Material m, const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                              double r, double half_length, std::vector<DrawItem>& out) const {
  const Eigen::Vector3f col = colour_of(v.colour);
  const Eigen::Vector3d h = R.col(2) * half_length;
  switch (v.shape) {
    case VisualShape::Box: {
      const Eigen::Vector3d e = v.size ? Eigen::Vector3d(0.5 * *v.size) : Eigen::Vector3d(r, r, half_length);
      out.push_back({Shape::Box, m, affine(R * e.asDiagonal(), c)});
      break;
    }
    case VisualShape::Sphere: out.push_back({Shape::Sphere, m, sphere_at(c, r)}); break;
    case VisualShape::Capsule:
      out.push_back({Shape::Sphere, m, sphere_at(c - h, r)});
      out.push_back({Shape::Sphere, m, sphere_at(c + h, r)});
      [[fallthrough]];
    default: out.push_back({Shape::Cylinder, m, cylinder_between(c - h, c + h, r)}); break;
  }
  const size_t n = v.shape == VisualShape::Capsule ? 3 : 1;
  for (size_t i = out.size() - n; i < out.size(); ++i) out[i].colour = col;
}

void MechanismView::add_body(const Body& b, const Eigen::Matrix3d& R, const Eigen::Vector3d& o,
                             std::vector<DrawItem>& out, Eigen::Vector3d& end) const {
  const Material mat = b.carriage ? Material::Actuated : b.rod ? Material::Rod : Material::Link;
  const Eigen::Vector3d a = o + R * b.a;
  end = o + R * b.b;
  switch (b.shape) {
    case VisualShape::Box:
      out.push_back({Shape::Box, mat, affine(R * b.frame.R * b.half.asDiagonal(), o + R * b.frame.p)});
      break;
    case VisualShape::Sphere: out.push_back({Shape::Sphere, mat, sphere_at(o + R * b.frame.p, b.radius)}); break;
    case VisualShape::Capsule:
      out.push_back({Shape::Sphere, mat, sphere_at(a, b.radius)});
      out.push_back({Shape::Sphere, mat, sphere_at(end, b.radius)});
      [[fallthrough]];
    default: out.push_back({Shape::Cylinder, mat, cylinder_between(a, end, b.radius)}); break;
  }
  const size_t n = b.shape == VisualShape::Capsule ? 3 : 1;
  for (size_t i = out.size() - n; i < out.size(); ++i) out[i].colour = b.colour;
}

void MechanismView::build(const Snapshot& s, std::vector<DrawItem>& out) const {
  out.clear();
  // platform
  const Eigen::Matrix3d R_P = s.bodies[0].q.toRotationMatrix();
  const Eigen::Vector3d o_P = s.bodies[0].x - R_P * platform_com_;
  const Visual& pv = desc_.platform.visual;
  if (pv.shape == VisualShape::Default) {
    out.push_back({Shape::Platform, Material::Platform, affine(R_P * Eigen::Vector3d(1, 1, plate_h_).asDiagonal(), o_P)});
    out.back().colour = colour_of(pv.colour);
  } else {
    const Pose F = pv.origin.value_or(Pose{Eigen::Matrix3d::Identity(), platform_com_});
    double plate_r = 0;
    for (const auto& q : platform_outline_) plate_r = std::max(plate_r, q.norm());
    add_shape(pv, Material::Platform, R_P * F.R, o_P + R_P * F.p, pv.radius.value_or(plate_r),
              0.5 * pv.length.value_or(2 * plate_h_), out);
  }

  // links
  std::vector<Eigen::Vector3d> link_end(bodies_.size());
  for (size_t k = 0; k < bodies_.size(); ++k) {
    const BodyState& bs = s.bodies[k + 1];
    const Eigen::Matrix3d R = bs.q.toRotationMatrix();
    const Body& b = bodies_[k];
    const Eigen::Vector3d o = bs.x - R * b.com;  // the link frame's origin
    add_body(b, R, o, out, link_end[k]);
  }

  // joints
  for (size_t k = 0; k < symbols_.size(); ++k) {
    const JointSymbol& js = symbols_[k];
    const Symbol& sz = symbol_size_[k];
    const double r = sz.r;
    const JointState& j0 = s.joints[js.chain * n_ + js.first];
    const Material mat = js.actuated ? Material::Actuated : Material::Joint;
    const Eigen::Vector3d& p = j0.p;
    const size_t first_item = out.size();
    // where a prismatic joint's collar sits: at the mouth of the body before the slider, if there is one
    Eigen::Vector3d c = p;
    if (js.kind == JointKind::Prismatic)
      for (size_t b = 0; b < bodies_.size(); ++b)
        if (bodies_[b].chain == js.chain && bodies_[b].link == js.first - 1)
          c = link_end[b] - j0.axis * 0.6 * sz.pin_half;
    if (sz.visual->shape != VisualShape::Default) {
      const Eigen::Vector3d x = any_perpendicular(j0.axis);
      Eigen::Matrix3d R;
      R << x, j0.axis.cross(x), j0.axis;
      const double main = js.kind == JointKind::Revolute ? kPinRadius
                          : js.kind == JointKind::Universal ? kHubHalf
                          : js.kind == JointKind::Spherical ? kBallRadius : kCollarHalfWidth;
      add_shape(*sz.visual, mat, R, c, main * r, sz.pin_half, out);
      continue;
    }
    switch (js.kind) {
      case JointKind::Revolute: {
        const Eigen::Vector3d h = j0.axis * sz.pin_half;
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
      case JointKind::Prismatic:
        out.push_back({Shape::Box, mat,
                       box_frame(c, j0.axis, any_perpendicular(j0.axis), sz.pin_half, kCollarHalfWidth * r,
                                 kCollarHalfWidth * r)});
        break;
    }
    for (size_t i = first_item; i < out.size(); ++i) out[i].colour = colour_of(sz.visual->colour);
  }

  // rails of the prismatic joints on the base: square bars over the stroke
  for (const Rail& rail : rails_) {
    const Eigen::Vector3d d = rail.b - rail.a;
    out.push_back({Shape::Box, Material::Base,
                   box_frame(0.5 * (rail.a + rail.b), d, planar_ ? Eigen::Vector3d::UnitZ() : any_perpendicular(d),
                             0.5 * d.norm(), rail.half_width, rail.half_width),
                   true});
    out.back().colour = rail.colour;
  }

  // base
  if (planar_) {
    // a ground block behind each base pin, a strip behind each rail
    const double back = ground_d_;
    for (size_t k = 0; k < symbols_.size(); ++k) {
      if (symbols_[k].first != 0) continue;
      const double r = symbol_size_[k].r;
      const JointDesc& jd = desc_.chains[symbols_[k].chain].joints[0];
      if (symbols_[k].kind == JointKind::Prismatic && jd.rail.shown.value_or(true)) continue;  // its rail has a strip
      const double front = -symbol_size_[k].pin_half;
      const Eigen::Vector3d& a = jd.origin.p;
      const Eigen::Vector3d c(a.x(), a.y(), 0.5 * (back + front));
      out.push_back({Shape::Box, Material::Base,
                     box_frame(c, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 3.4 * r, 3.4 * r,
                               0.5 * (front - back)),
                     true});
    }
    for (const Rail& rail : rails_) {
      const Eigen::Vector3d d = rail.b - rail.a, m = 0.5 * (rail.a + rail.b);
      const double front = -rail.half_width;
      out.push_back({Shape::Box, Material::Base,
                     box_frame(Eigen::Vector3d(m.x(), m.y(), 0.5 * (back + front)), d, Eigen::Vector3d::UnitZ().cross(d),
                               0.5 * d.norm(), 2.2 * rail.half_width, 0.5 * (front - back)),
                     true});
    }
  } else {
    out.push_back({Shape::Base, Material::Base, base_model_, true});
    const double top = ground_d_ + 2 * base_h_;
    for (size_t r = 0; r < mount_points_.size(); ++r) {
      const double rr = chain_radius_[r];
      const Eigen::Vector3d& b = mount_points_[r];
      const double z1 = b.z() - kHubHalf * rr;
      if (!(z1 > top + 1e-9)) continue;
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
