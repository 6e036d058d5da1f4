// Runtime description of a fully parallel closed-chain mechanism, as read from
// a mechanism file (assets/mechanisms/*.json). It is converted once into the
// fixed-size Model<N> (model.hpp) that the algorithms use.
//
// A mechanism is a fixed base, N_L serial chains of 1-DOF joints that all end
// on one platform, and the platform itself. Universal and spherical joints are
// written as consecutive revolutes with intersecting axes. The paper's "fully
// parallel" case is required: every chain has N_j = N_o joints, exactly one of
// them actuated, and N_L = N_o chains, so N_a = N_o and each chain Jacobian
// rG_phi^u is square (needed by ICTM, eq 34).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace loopsim {

enum class JointType { Revolute, Prismatic };
enum class TaskSpace { Planar, Spatial };  // u = (x, y, theta) or the platform twist (v, w)

inline int task_dim(TaskSpace t) { return t == TaskSpace::Planar ? 3 : 6; }

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// How a body or a joint looks (the optional "visual" of a mechanism file, in
// the spirit of URDF's <visual>); it does not enter the dynamics. Every field
// is optional: what is not given takes the renderer's default
// (render/gl/mechanism_view.hpp).
enum class VisualShape { Default, Cylinder, Box, Sphere, Capsule };
struct Visual {
  VisualShape shape = VisualShape::Default;  // Default: the rod of a body, the symbol of a joint's kind
  std::optional<double> radius;              // cylinder, capsule, sphere, a joint symbol's size, m
  std::optional<double> length;              // cylinder, capsule (the straight part), m
  std::optional<Eigen::Vector3d> size;       // box: full extents along the shape's x, y, z, m
  std::optional<Pose> origin;                // bodies: the shape's frame in the link frame (its axis: z)
  std::optional<Eigen::Vector3d> colour;     // sRGB, each in [0, 1]
};
// The rail of a prismatic joint: a bar along its axis over its stroke.
struct RailVisual {
  std::optional<bool> shown;                 // default: shown for a prismatic joint fixed to the base
  std::optional<double> length;              // default: the joint's range (upper - lower)
  std::optional<double> centre;              // joint coordinate of the rail's middle (default: the range's)
  std::optional<double> radius;
  std::optional<Eigen::Vector3d> colour;
};

struct JointDesc {
  std::string name;
  JointType type = JointType::Revolute;
  Pose origin;                                     // parent link frame -> joint frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(); // unit, in the joint frame
  bool actuated = false;
  double seed = 0.0;                               // Newton start for the assembly solve
  double lower = -1e300, upper = 1e300;            // admissible range at assembly (stroke, branch)
  bool limits_motion = false;                      // the range also bounds the motion ("range", not "branch")
  Visual visual;                                   // of the joint's symbol (the first joint of a U or S joint)
  RailVisual rail;                                 // prismatic joints only
};

struct BodyDesc {
  std::string name;
  int link = -1;  // index of the joint whose child link carries the body; -1: the platform
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       // in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   // about the COM, in the link frame
  Visual visual;
};

struct ChainDesc {
  std::string name;
  std::vector<JointDesc> joints;
  Pose platform_frame;             // last link frame -> platform frame
  std::vector<BodyDesc> bodies;
  int actuated_index() const {
    for (size_t j = 0; j < joints.size(); ++j)
      if (joints[j].actuated) return static_cast<int>(j);
    return -1;
  }
};

struct MechanismDesc {
  std::string name;
  std::string file;
  TaskSpace task = TaskSpace::Spatial;
  std::vector<ChainDesc> chains;
  BodyDesc platform;
  Pose home;  // platform pose at the home configuration
};

// Throws loopsim::InputError naming the file and field on any inconsistency
// (chain count, joint count, actuated joints, masses, inertia, planar axes).
void validate(const MechanismDesc& m);
// The same without the fully parallel conditions (any chain count and
// length, any actuated joints): what the general path takes.
void validate_chains(const MechanismDesc& m);
// Why m is not fully parallel (the first failed condition as validate words
// it), or "" where it is.
std::string fully_parallel_problem(const MechanismDesc& m);

// The platform's and every chain body's mass, kg.
inline double total_mass(const MechanismDesc& m) {
  double s = m.platform.mass;
  for (const ChainDesc& c : m.chains)
    for (const BodyDesc& b : c.bodies) s += b.mass;
  return s;
}

}  // namespace loopsim
