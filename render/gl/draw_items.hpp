// What a drawing of a mechanism is made of, whichever description it comes
// from (a chain mechanism: mechanism_view.hpp; a graph mechanism:
// graph_view.hpp): unit primitives under model matrices, each with a
// material, and the layout that the scene (scene_draw.hpp), the camera
// (camera.hpp) and the overlay's joint key (overlay.hpp) read: planar or
// spatial, the ground, the scale, the plates' outlines and the joint symbols.
#pragma once

#include <algorithm>
#include <vector>

#include <Eigen/Core>

namespace loopsim::render {

enum class Shape { Cylinder, Sphere, Box, Cone, Platform, Base };
enum class Material { Link, Rod, Joint, Actuated, Platform, Base, AxisX, AxisY, AxisZ, Ghost, Count };
enum class JointKind { Revolute, Prismatic, Universal, Spherical };

struct DrawItem {
  Shape shape;
  Material material;
  Eigen::Matrix4f model;  // unit primitive -> world
  bool fixed = false;     // never moves (base, ground blocks, world frame): drawn once into the background
  bool ghost = false;     // translucent, no shadow: the comparison world (scene_draw.hpp)
  Eigen::Vector3f colour = Eigen::Vector3f::Constant(-1.0f);  // sRGB from a "visual"; negative: the material's
  bool has_colour() const { return colour.x() >= 0.0f; }
};

// A joint as drawn. A chain mechanism's: `count` consecutive joints of chain
// `chain` starting at `first`. A graph mechanism's: chain -1, `first` the
// first tree joint of the run (`count` of them, each the next one's parent),
// or, for a cut, the number of tree joints plus the cut's index.
struct JointSymbol {
  JointKind kind;
  int chain, first, count;
  bool actuated;
};

class MechanismLayout {
 public:
  bool planar() const { return planar_; }
  const Eigen::Vector3d& up() const { return up_; }                   // world up (planar: +y)
  const Eigen::Vector3d& ground_normal() const { return ground_n_; }  // planar: +z (the backdrop)
  double ground_offset() const { return ground_d_; }  // ground plane: ground_normal . x = offset
  // A chain mechanism's: the centre of its base joints, the base's radius about
  // it, the platform's height above it at home. A graph mechanism's: the
  // centre of the box of its start pose, half that box's diagonal, 0.
  const Eigen::Vector3d& centre() const { return centre_; }
  double extent() const { return extent_; }  // m
  double home_height() const { return home_height_; }  // along up(), m
  double size() const { return size_; }  // the mechanism's span, m
  double min_link_radius() const { return 0.004 * size_; }  // ~2 px at the default camera, 720 lines
  const std::vector<JointSymbol>& joints() const { return symbols_; }
  bool has_kind(JointKind k) const {
    return std::any_of(symbols_.begin(), symbols_.end(), [k](const JointSymbol& s) { return s.kind == k; });
  }

  // Outlines (plate frame xy) of the platform plate and the base plate, and
  // their half-thicknesses: the meshes Shape::Platform and Shape::Base.
  const std::vector<Eigen::Vector2d>& platform_outline() const { return platform_outline_; }
  const std::vector<Eigen::Vector2d>& base_outline() const { return base_outline_; }
  double platform_half_thickness() const { return plate_h_; }
  double base_half_thickness() const { return base_h_; }
  double corner_round() const { return round_; }

 protected:
  MechanismLayout() = default;
  ~MechanismLayout() = default;

  bool planar_ = false;
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ(), ground_n_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  double ground_d_ = 0, extent_ = 1, home_height_ = 0, size_ = 1;
  std::vector<JointSymbol> symbols_;
  std::vector<Eigen::Vector2d> platform_outline_, base_outline_;
  double plate_h_ = 0, base_h_ = 0, round_ = 0;
};

// Model matrices of the unit primitives (meshes.hpp).
Eigen::Matrix4f cylinder_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius);
// A box centred at `centre` with its x along `x`, y along the part of `y_hint`
// perpendicular to x, and half extents (hx, hy, hz).
Eigen::Matrix4f box_frame(const Eigen::Vector3d& centre, const Eigen::Vector3d& x, const Eigen::Vector3d& y_hint,
                          double hx, double hy, double hz);
Eigen::Matrix4f sphere_at(const Eigen::Vector3d& centre, double radius);

}  // namespace loopsim::render
