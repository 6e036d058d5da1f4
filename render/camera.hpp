// The orbit camera: a target, a distance, an azimuth about the world up axis
// and an elevation above the horizontal plane, a vertical field of view.
//   spatial (z up): eye = target + d (cos el cos az, cos el sin az, sin el)
//   planar (y up, the mechanism in the xy plane, looked at from +z):
//                   eye = target + d (cos el sin az, sin el, cos el cos az)
#pragma once

#include <Eigen/Core>

#include "render/mechanism_view.hpp"
#include "sim/render_settings.hpp"

namespace loopsim::render {

struct Camera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double distance = 3.0;
  double azimuth_deg = 0.0, elevation_deg = 20.0, fov_deg = 40.0;
  bool planar = false;

  Eigen::Vector3d eye() const;
  Eigen::Vector3d up() const;
  Eigen::Matrix4f view() const;                 // world -> eye
  Eigen::Matrix4f projection(double aspect) const;  // eye -> clip (OpenGL, z in [-1, 1])
};

// The mechanism's default camera with the scene's settings on top.
Camera make_camera(const MechanismView& view, const CameraSettings& settings);

}  // namespace loopsim::render
