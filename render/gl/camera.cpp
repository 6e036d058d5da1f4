#include "render/gl/camera.hpp"

#include <algorithm>
#include <cmath>

namespace loopsim::render {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

Eigen::Vector3d Camera::eye() const {
  const double az = azimuth_deg * kDeg, el = elevation_deg * kDeg;
  const Eigen::Vector3d d = planar ? Eigen::Vector3d(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az))
                                   : Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  return target + distance * d;
}

Eigen::Vector3d Camera::up() const { return planar ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ(); }

Eigen::Matrix4f Camera::view() const {
  const Eigen::Vector3d e = eye();
  const Eigen::Vector3d f = (target - e).normalized();
  const Eigen::Vector3d s = f.cross(up()).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d V = Eigen::Matrix4d::Identity();
  V.block<1, 3>(0, 0) = s.transpose();
  V.block<1, 3>(1, 0) = u.transpose();
  V.block<1, 3>(2, 0) = -f.transpose();
  V(0, 3) = -s.dot(e);
  V(1, 3) = -u.dot(e);
  V(2, 3) = f.dot(e);
  return V.cast<float>();
}

Eigen::Matrix4f Camera::projection(double aspect) const {
  const double n = 0.05 * distance, f = 20.0 * distance;
  const double t = 1.0 / std::tan(0.5 * fov_deg * kDeg);
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = t / aspect;
  P(1, 1) = t;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  P(0, 2) = -shift_x;  // ndc = (t / aspect) x / depth + shift_x
  P(1, 2) = -shift_y;
  return P.cast<float>();
}

Camera make_camera(const MechanismLayout& v, const CameraSettings& c) {
  Camera cam;
  cam.planar = v.planar();
  if (v.planar()) {
    cam.target = v.centre();
    cam.distance = 3.4 * v.extent();
    cam.azimuth_deg = 15.0;
    cam.elevation_deg = 12.0;
  } else {
    cam.target = v.centre() + v.up() * 0.5 * v.home_height();
    cam.distance = 3.8 * v.extent();
    cam.azimuth_deg = -55.0;
    cam.elevation_deg = 20.0;
  }
  cam.fov_deg = 40.0;
  if (c.target) cam.target = *c.target;
  if (c.distance) cam.distance = *c.distance;
  if (c.azimuth_deg) cam.azimuth_deg = *c.azimuth_deg;
  if (c.elevation_deg) cam.elevation_deg = *c.elevation_deg;
  if (c.fov_deg) cam.fov_deg = *c.fov_deg;
  return cam;
}

Eigen::Matrix3d view_basis(const Camera& cam) {
  const Eigen::Vector3d back = (cam.eye() - cam.target).normalized();
  const Eigen::Vector3d side = cam.up().cross(back).normalized(), up = back.cross(side);  // as in view()
  Eigen::Matrix3d B;
  B << side.transpose(), up.transpose(), back.transpose();
  return B;
}

void extend_bounds(const MechanismLayout& v, const std::vector<DrawItem>& items, Eigen::AlignedBox3d& box,
                   const Eigen::Matrix3d& basis) {
  // each unit primitive's own box (meshes.hpp), its corners taken to the world
  auto outline_box = [](const std::vector<Eigen::Vector2d>& o, double grow) {
    Eigen::AlignedBox2d b;
    for (const auto& p : o) b.extend(p);
    if (b.isEmpty()) b.extend(Eigen::Vector2d::Zero());
    return Eigen::AlignedBox3d(Eigen::Vector3d(b.min().x() - grow, b.min().y() - grow, -1.0),
                               Eigen::Vector3d(b.max().x() + grow, b.max().y() + grow, 1.0));
  };
  const Eigen::AlignedBox3d unit(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const Eigen::AlignedBox3d rod(Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 1));
  const Eigen::AlignedBox3d plate = outline_box(v.platform_outline(), v.corner_round());
  const Eigen::AlignedBox3d base = v.planar() ? unit : outline_box(v.base_outline(), 0.15 * v.extent());
  for (const DrawItem& it : items) {
    if (it.ghost) continue;
    const Eigen::AlignedBox3d& local = it.shape == Shape::Cylinder || it.shape == Shape::Cone ? rod
                                       : it.shape == Shape::Platform                         ? plate
                                       : it.shape == Shape::Base                             ? base
                                                                                             : unit;
    const Eigen::Matrix4d M = it.model.cast<double>();
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c = local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      box.extend(basis * (M.topLeftCorner<3, 3>() * c + M.topRightCorner<3, 1>()));
    }
  }
}

FreeArea free_area(const RenderSettings& rs, int width, int height, bool overlay) {
  FreeArea a{0.0, 0.0, double(width), double(height)};
  if (!overlay) return a;
  const double s = height / 720.0, margin = 12 * s, gap = 10 * s;
  bool left = false, right = false;
  for (const PlotSettings& p : rs.plots) (static_cast<int>(p.corner) % 2 == 1 ? right : left) = true;
  if (right) a.x1 = width - margin - 440 * s - gap;
  if (left) a.x0 = margin + 440 * s + gap;
  if (rs.info) a.y0 = margin + 50 * s + gap;               // the title and status panel, top left
  if (rs.legend) a.y1 = height - (margin + 80 * s + gap);  // the joint key, bottom left (up to 3 kinds)
  if (a.x1 - a.x0 < 0.25 * width) a = FreeArea{0.0, a.y0, double(width), double(height)};  // too narrow: all of it
  return a;
}

Camera frame_bounds(const MechanismLayout& v, const CameraSettings& cs, const Eigen::AlignedBox3d& box,
                    const FreeArea& area, int width, int height) {
  Camera cam = make_camera(v, cs);
  if (box.isEmpty() || (cs.target && cs.distance)) return cam;
  const double aspect = double(width) / height;
  const Eigen::Matrix3d B = view_basis(cam);  // the box's axes: side, up, back
  if (!cs.target) {
    cam.target = B.transpose() * box.center();  // the direction does not depend on the target
    // the target lands in the middle of the free area
    cam.shift_x = (area.x0 + area.x1) / width - 1.0;
    cam.shift_y = 1.0 - (area.y0 + area.y1) / height;
  }
  if (cs.distance) return cam;
  // the nearest eye distance d at which every corner of the box projects
  // within the free area, less a margin: a corner q (from the target; side,
  // up, back) at depth d - q.back needs d >= q.back + t |q.side| / h
  const double kMargin = 0.92;
  const double hx = kMargin * (area.x1 - area.x0) / width, hy = kMargin * (area.y1 - area.y0) / height;
  const double t = 1.0 / std::tan(0.5 * cam.fov_deg * kDeg);
  const Eigen::Vector3d target_b = B * cam.target;
  double d = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d q = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)) - target_b;
    d = std::max(d, q.z() + std::max(t / aspect * std::abs(q.x()) / hx, t * std::abs(q.y()) / hy));
  }
  cam.distance = std::clamp(d, 1e-3, 1e4);
  return cam;
}

}  // namespace loopsim::render
