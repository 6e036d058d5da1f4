// What the picture of a mechanism is made of, worked out on the CPU from the
// mechanism description and a snapshot (no GL): a list of unit primitives
// under model matrices, each with a material.
//
// Geometry comes from the mechanism itself, unless its file gives a "visual"
// (sim/model/mechanism.hpp: a shape, its size and colour per body and joint, in the
// spirit of URDF's <visual>):
// - a link body is a rod from its link frame origin through its centre of
//   mass, twice as long as the origin-to-COM distance (uniform rod), with the
//   radius of a solid cylinder of its axial inertia, r = sqrt(2 I_axial / m):
//   the shoulder's 0.30 m links, the Stewart legs' 0.70 m lower cylinders
//   (r = 3 cm) and upper rods (r = 2 cm) come out at their real sizes. A body
//   with its COM at the link origin runs to the next joint instead. No link
//   is thinner than min_link_radius() (a few pixels at the default camera);
// - consecutive revolutes of a chain at one point form a universal joint (two)
//   or a spherical joint (three); a lone revolute is a pin, a prismatic joint
//   a collar at the end of the body before it (a carriage, for a prismatic
//   joint fixed to the base, on a rail over its stroke). A symbol is sized
//   from its neighbouring links: the thicker one's radius, at most a fixed
//   share of the shorter one's length (and of the platform's radius), so
//   that pins never hide short links or a small platform;
// - the platform is a plate through the chains' attachment points, the base a
//   plate (spatial) or a ground frame (planar) under the chains' first joints.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "render/gl/draw_items.hpp"
#include "sim/model/mechanism.hpp"
#include "sim/model/snapshot.hpp"

namespace loopsim::render {

class MechanismView : public MechanismLayout {
 public:
  explicit MechanismView(const MechanismDesc& m);

  // The items of one instant, appended to `out` (which is cleared first).
  void build(const Snapshot& s, std::vector<DrawItem>& out) const;
  // The moving items of `s` as a ghost (render --compare-ode: the ODE world),
  // appended to `out` without clearing it: Material::Ghost, grown by
  // kGhostGrowth across (cylinders keep their length, so that their ends stay
  // at the joints) so that a ghost that coincides with the solid mechanism
  // still shows as a sheath around it. `scratch` is a work list.
  void build_ghost(const Snapshot& s, std::vector<DrawItem>& out, std::vector<DrawItem>& scratch) const;
  static constexpr double kGhostGrowth = 1.12;

 private:
  // A body as drawn, in its link frame: a rod a -> b of some radius, or a
  // box / sphere in a frame of its own.
  struct Body {
    int chain;
    int link;
    Eigen::Vector3d com;  // the mechanism's (not the visual's): locates the link frame
    VisualShape shape;    // Default: a rod
    Eigen::Vector3d a, b; // rod (cylinder, capsule) ends
    double radius;
    Pose frame;           // box, sphere: the shape's frame
    Eigen::Vector3d half; // box half extents
    double length;        // its longest extent (sizes the joint symbols next to it)
    bool rod;             // carried after a prismatic joint (piston rod)
    bool carriage;        // the moving part of an actuated slider on the base: drawn as actuated
    Eigen::Vector3f colour;
  };
  struct Symbol {
    double r;             // reference radius
    double pin_half;      // half length of a pin or collar
    const Visual* visual; // the joint's visual (shape, colour)
  };
  struct Rail {
    Eigen::Vector3d a, b; // ends, world
    double half_width;
    Eigen::Vector3f colour;
  };
  // The constructor's steps, in order (mechanism_view.cpp).
  void measure_base(const MechanismDesc& m);
  static Body make_body(const ChainDesc& c, int chain, const BodyDesc& bd, double r_min);
  double make_platform(const MechanismDesc& m, double r_min);  // the plate's radius
  void make_symbols(const MechanismDesc& m);
  void size_symbols(const MechanismDesc& m, double r_min, double plate_r);
  void make_rails(const MechanismDesc& m);
  void place_ground(const MechanismDesc& m, double r0);
  // build()'s parts (mechanism_items.cpp).
  void add_body(const Body& b, const Eigen::Matrix3d& R, const Eigen::Vector3d& o, std::vector<DrawItem>& out,
                Eigen::Vector3d& end) const;
  void add_shape(const Visual& v, Material m, const Eigen::Matrix3d& R, const Eigen::Vector3d& c, double r,
                 double half_length, std::vector<DrawItem>& out) const;
  void add_platform(const Eigen::Matrix3d& R_P, const Eigen::Vector3d& o_P, std::vector<DrawItem>& out) const;
  void add_joint(size_t k, const Snapshot& s, const std::vector<Eigen::Vector3d>& link_end,
                 std::vector<DrawItem>& out) const;
  void add_rails(std::vector<DrawItem>& out) const;
  void add_planar_base(std::vector<DrawItem>& out) const;
  void add_spatial_base(std::vector<DrawItem>& out) const;
  void add_triads(const Eigen::Matrix3d& R_P, const Eigen::Vector3d& o_P, std::vector<DrawItem>& out) const;

  const MechanismDesc& desc_;
  int n_;
  Eigen::Vector3d platform_com_;
  std::vector<Body> bodies_;     // snapshot order without the platform
  std::vector<double> chain_radius_;  // reference radius of the base mounts of each chain
  std::vector<Symbol> symbol_size_;   // per symbols_ entry
  std::vector<Rail> rails_;
  Eigen::Matrix4f base_model_;
  std::vector<Eigen::Vector3d> base_points_;   // each chain's first joint
  std::vector<Eigen::Vector3d> mount_points_;  // where each chain meets the base (a rail's lower end)
};

}  // namespace loopsim::render
