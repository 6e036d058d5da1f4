#include "render/camera.hpp"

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
  return P.cast<float>();
}

Camera make_camera(const MechanismView& v, const CameraSettings& c) {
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

}  // namespace loopsim::render
