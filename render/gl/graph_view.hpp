// The picture of a graph mechanism (sim/model/graph_mechanism.hpp: bodies on
// a tree of 1-DOF joints, loops closed by cuts), worked out on the CPU from
// the mechanism and the body poses of an instant (GraphData's R and p after
// graph_positions), as the same items a chain mechanism's picture is made of
// (draw_items.hpp), so that the scene, the camera, the overlay and the frame
// output are those of the chain path.
//
// - A body is a rod from its frame's origin (where its parent joint sits) to
//   every point where something attaches to it: its child joints' origins and
//   its cut frames. A body with none of them away from its origin is a rod
//   through its centre of mass, twice as long as the origin-to-COM distance,
//   or a ball where the COM is at the origin (a massless one of that kind,
//   the inner link of a universal or spherical joint, is not drawn). A rod's
//   radius is that of a solid cylinder of the body's inertia about the rod,
//   r = sqrt(2 I_axial / m), as mechanism_view.hpp's links; on a body with
//   several rods at most a tenth of its longest rod (a plate's inertia would
//   make fat spokes); never thinner than min_link_radius(). A body carried by
//   a prismatic joint on a moving body (a piston) is chrome, with a rod from
//   the joint's collar to its own origin.
// - Tree joints: a revolute is a pin along its axis; two or three revolutes
//   through one point, joined by massless links with nothing else on them,
//   are a universal joint (a cross) or a spherical one (a ball); a prismatic
//   joint is a collar on its parent at the joint frame, or, on the ground, a
//   carriage on a rail along its axis. Actuated joints are orange.
// - Cuts are drawn as the joint they close: point (spherical) a ball,
//   revolute a pin along z_a, universal a cross of z_a and z_b, prismatic a
//   collar on body b sliding along z_a (a guide from frame a to it), planar a
//   pin along z_a (the plane's normal), weld a small block.
// - Symbols are sized as mechanism_view.hpp's: from the thicker of the
//   bodies they join, at most a share of the shorter one's length; here also
//   at most 4% of the span across (the pins of chunky links would hide
//   them), and always wider than the rods they join, so that a pin shows on
//   a thick short link.
// - The mechanism is planar when every revolute axis (tree joints and
//   revolute or planar cuts) is along the world z axis at the start and
//   every prismatic one lies in the xy plane: then it is drawn as the chain
//   path draws a planar mechanism, in front of a backdrop, its ground pins on
//   blocks joined by a ground frame. Otherwise (a planar mechanism in another
//   plane too) it stands on a floor below its start pose, z up, its ground
//   joints on pedestals on a base plate.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "render/gl/draw_items.hpp"
#include "sim/model/graph_data.hpp"
#include "sim/model/graph_mechanism.hpp"

namespace loopsim::render {

class GraphView : public MechanismLayout {
 public:
  // `q`: the start pose (closed loops), where the sizes, the ground and
  // planar or spatial are worked out. InputError where g is not valid.
  GraphView(const GraphMechanism& g, const Eigen::VectorXd& q);

  // The items at the body poses of `d` (after graph_positions), into `out`
  // (cleared first).
  void build(const GraphData& d, std::vector<DrawItem>& out) const { build(d.R, d.p, out); }
  // The same at the pose q (every tree coordinate): the body poses worked out
  // into `scratch` (make_graph_data of mechanism(); graph_positions) first.
  void build(const Eigen::VectorXd& q, GraphData& scratch, std::vector<DrawItem>& out) const;
  // The same from the poses (world, body frame -> world) of bodies 0..B.
  void build(const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Vector3d>& p,
             std::vector<DrawItem>& out) const;

  const GraphMechanism& mechanism() const { return g_; }

 private:
  struct Rod {
    Eigen::Vector3d a, b;  // ends, body frame
    double radius;
  };
  struct Body {
    std::vector<Rod> rods;
    double ball = 0;       // > 0: drawn as a ball of this radius at the COM
    double r_max = 0;      // its thickest rod
    double length = 0;     // its longest extent
    Material material = Material::Link;
    int parent_joint = -1;
    bool piston = false;   // carried by a prismatic joint on a moving body
  };
  enum class Look { Pin, Cross, Ball, Collar, Carriage, Block };
  struct Symbol {
    Look look;
    bool actuated = false;
    int joint = -1, joint2 = -1;  // tree: the run's first joint, a cross's second one
    int last = -1;                // the run's last joint
    int cut = -1;                 // a cut
    double r = 0, half = 0;       // reference radius, half length of a pin or collar
  };

  void make_bodies(const GraphData& home, double r_min);
  void make_symbols(const GraphData& home);
  void size_symbols(double r_min);
  void make_ground(const GraphData& home);
  double depth(const Symbol& s, const Eigen::Vector3d& axis) const;  // half extent along z
  void add_symbol(const Symbol& s, const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Vector3d>& p,
                  std::vector<DrawItem>& out) const;

  GraphMechanism g_;
  std::vector<Body> bodies_;      // per body; the ground's is empty
  std::vector<Symbol> drawn_;     // every symbol; symbols_ lists those of the joint key
  std::vector<DrawItem> fixed_;   // the ground: the same at every instant
};

}  // namespace loopsim::render
