// The fields that the chain format (mechanism_io.cpp) and the graph format
// (graph_io.cpp) of a mechanism file share.
#pragma once

#include <string>

#include <Eigen/Core>

#include "sim/io/json_reader.hpp"
#include "sim/model/mechanism.hpp"

namespace loopsim {

// {"<position_key>": [x, y, z], "rpy" | "R": ...}: a frame in its parent's,
// both optional (identity).
Pose read_pose(JsonObject o, const char* position_key);

// 3 principal moments or 6 components (Ixx Iyy Izz Ixy Ixz Iyz), kg m^2,
// positive semi-definite and within the triangle inequality.
Eigen::Matrix3d read_inertia(JsonObject& o, const std::string& key);

// A joint's "type" (revolute, prismatic), "origin" (optional, identity) and
// "axis" (unit within 1e-9, then normalised).
void read_joint_motion(JsonObject& o, JointType& type, Pose& origin, Eigen::Vector3d& axis);

}  // namespace loopsim
