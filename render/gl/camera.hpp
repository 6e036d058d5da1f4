// The orbit camera: a target, a distance, an azimuth about the world up axis
// and an elevation above the horizontal plane, a vertical field of view.
//   spatial (z up): eye = target + d (cos el cos az, cos el sin az, sin el)
//   planar (y up, the mechanism in the xy plane, looked at from +z):
//                   eye = target + d (cos el sin az, sin el, cos el cos az)
//
// Framing (frame_bounds): the default camera of `loopsim render` looks at the
// box the mechanism fills over the whole motion (found by a quick pre-pass),
// from the mechanism's default direction, at the distance that fits the box
// into the part of the frame the overlay panels leave free, with the
// projection shifted so that the box's centre lands in the middle of that
// part (shift_x, shift_y: where the target appears, in normalised device
// coordinates).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "render/gl/mechanism_view.hpp"
#include "sim/model/render_settings.hpp"

namespace loopsim::render {

struct Camera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double distance = 3.0;
  double azimuth_deg = 0.0, elevation_deg = 20.0, fov_deg = 40.0;
  bool planar = false;
  double shift_x = 0.0, shift_y = 0.0;  // the target's place on screen, NDC (0, 0: the centre)

  Eigen::Vector3d eye() const;
  Eigen::Vector3d up() const;
  Eigen::Matrix4f view() const;                 // world -> eye
  Eigen::Matrix4f projection(double aspect) const;  // eye -> clip (OpenGL, z in [-1, 1])
};

// The mechanism's default camera with the scene's settings on top.
Camera make_camera(const MechanismLayout& view, const CameraSettings& settings);

// The box that `items` fill (ghost items left out), added to `box`, in the
// axes of `basis` (rows: the camera's side, up and backward directions, see
// view_basis(); identity: the world box).
void extend_bounds(const MechanismLayout& view, const std::vector<DrawItem>& items, Eigen::AlignedBox3d& box,
                   const Eigen::Matrix3d& basis = Eigen::Matrix3d::Identity());
Eigen::Matrix3d view_basis(const Camera& camera);

// The pixel rectangle (top-down, [x0, x1) x [y0, y1)) of a width x height frame
// that the overlay of `settings` leaves free (render/gl/overlay.cpp's layout:
// the title panel at the top left, the joint key at the bottom left, plots
// 440 px wide at 720 lines on their side).
struct FreeArea {
  double x0, y0, x1, y1;
};
FreeArea free_area(const RenderSettings& settings, int width, int height, bool overlay);

// make_camera's view direction with `box` (in the axes of view_basis() of that
// camera: a box aligned with the screen frames tightly) framed in `area` (see
// above); what `settings` gives (a target, a distance) is kept, and then the
// target is not shifted off the centre.
Camera frame_bounds(const MechanismLayout& view, const CameraSettings& settings, const Eigen::AlignedBox3d& box,
                    const FreeArea& area, int width, int height);

}  // namespace loopsim::render
