// Reading a mechanism file in the graph format (docs/scene-format.md, "Graph
// mechanisms"): bodies, each carried by one 1-DOF joint from a parent body
// (the ground or another body), and loops, each a cut that closes a chain of
// bodies back onto another body.
//
//   {"name": "crank-rocker", "ground": "ground",
//    "bodies": [{"name": "crank", "mass": 0.5, "com": [0.05, 0, 0], "inertia": [..],
//                "joint": {"name": "crank.pin", "type": "revolute", "parent": "ground",
//                          "origin": {"xyz": [0, 0, 0]}, "axis": [0, 0, 1], "actuated": true}}, ...],
//    "loops": [{"name": "rocker.pin", "closes": "revolute",
//               "a": {"body": "coupler", "xyz": [0.35, 0, 0]}, "b": {"body": "rocker", "xyz": [0.3, 0, 0]}}]}
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/model/graph_mechanism.hpp"

namespace loopsim {

// Every error is an InputError naming the file and the field.
GraphMechanism load_graph_mechanism(const std::string& path);
GraphMechanism read_graph_mechanism(const nlohmann::json& j, const std::string& file);

// A file in the graph format has "bodies" and no "chains".
bool is_graph_mechanism(const nlohmann::json& j);

// "weld", "point" (or "spherical"), "revolute", "universal", "prismatic", "planar".
bool parse_cut_kind(const std::string& name, CutKind& kind);
const char* cut_kind_name(CutKind kind);

}  // namespace loopsim
