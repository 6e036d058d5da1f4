// MechanismView's items of an instant (mechanism_view.hpp): the platform,
// the links, the joint symbols, the rails, the base and the frame triads
// under the model matrices of a snapshot, and the ghost of a second world.
// What they are sized from is worked out once in mechanism_view.cpp.
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "render/gl/mechanism_parts.hpp"
#include "render/gl/mechanism_view.hpp"

namespace loopsim::render {
using namespace mechanism_detail;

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
  add_platform(R_P, o_P, out);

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
  for (size_t k = 0; k < symbols_.size(); ++k) add_joint(k, s, link_end, out);
  add_rails(out);
  if (planar_) add_planar_base(out);
  else add_spatial_base(out);
  add_triads(R_P, o_P, out);
}

// The platform's plate (or its visual's shape) at pose (R_P, o_P) of its frame.
void MechanismView::add_platform(const Eigen::Matrix3d& R_P, const Eigen::Vector3d& o_P,
                                 std::vector<DrawItem>& out) const {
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
}

// Joint symbol k at snapshot s; link_end: where each body's rod ends.
void MechanismView::add_joint(size_t k, const Snapshot& s, const std::vector<Eigen::Vector3d>& link_end,
                              std::vector<DrawItem>& out) const {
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
    return;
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

// The rails of the prismatic joints on the base: square bars over the stroke.
void MechanismView::add_rails(std::vector<DrawItem>& out) const {
  for (const Rail& rail : rails_) {
    const Eigen::Vector3d d = rail.b - rail.a;
    out.push_back({Shape::Box, Material::Base,
                   box_frame(0.5 * (rail.a + rail.b), d, planar_ ? Eigen::Vector3d::UnitZ() : any_perpendicular(d),
                             0.5 * d.norm(), rail.half_width, rail.half_width),
                   true});
    out.back().colour = rail.colour;
  }
}

// The planar base: a ground block behind each base pin, a strip behind each rail.
void MechanismView::add_planar_base(std::vector<DrawItem>& out) const {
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
}

// The spatial base: the plate and a pedestal under each chain's mount above it.
void MechanismView::add_spatial_base(std::vector<DrawItem>& out) const {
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

// Frame triads: the platform's, and the world's at the base centre (spatial).
void MechanismView::add_triads(const Eigen::Matrix3d& R_P, const Eigen::Vector3d& o_P,
                               std::vector<DrawItem>& out) const {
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
