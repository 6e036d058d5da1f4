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
//
// or as a joint graph ("Joint graph"): bodies without "joint" and a top-level
// "joints" array, each joint joining a "parent" and a "child" body; loopsim
// chooses the spanning tree (graph_spanning_tree.hpp) and makes every other
// joint a cut.
//
//   {"name": "crank-rocker", "bodies": [{"name": "crank", "mass": 0.5, ..}, ..],
//    "joints": [{"name": "crank.pin", "type": "revolute", "parent": "ground", "child": "crank",
//                "axis": [0, 0, 1], "actuated": true}, ..,
//               {"name": "rocker.pin", "type": "revolute", "parent": "coupler", "child": "rocker",
//                "origin": {"xyz": [0.35, 0, 0]}, "child_frame": {"xyz": [0.3, 0, 0]}, "axis": [0, 0, 1]}]}
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/model/graph_mechanism.hpp"

namespace loopsim {

// A joint of a joint-graph file that loopsim made a cut.
struct ChosenCut {
  std::string joint;              // its name, which the cut keeps
  std::string type;               // its type in the file ("revolute", "spherical", ..)
  bool carries = true;            // 1 DOF; a joint of another type is always a cut
  std::vector<std::string> loop;  // the tree joints of its loop, from its parent body round to its child body
};

// A graph file: the mechanism and its home guess, each joint's "home"
// coordinate (rad or m, default 0), from which the loops are closed. A file in
// the chain format adds, per chain, a target for the assembly: the chain's
// platform frame at the mechanism's home pose (graph_reach_targets). A joint
// graph adds the cuts loopsim chose, in file order (mechanism.cuts begins
// with them, the file's "loops" follow).
struct GraphFile {
  GraphMechanism mechanism;
  Eigen::VectorXd home;
  std::vector<GraphCut> home_targets;
  bool joint_graph = false;
  std::vector<ChosenCut> chosen_cuts;
};

// A chain-format mechanism as a graph (graph_from_chains.hpp: joints named
// "chain/joint"), its joints' seeds as the home guess and the home targets.
GraphFile graph_file_from_chains(const MechanismDesc& m);

// Whether a mechanism file runs on the general path: the graph format, or
// the chain format with chains that are not fully parallel (other counts
// or lengths, other actuated joints).
bool runs_on_general_path(const nlohmann::json& j, const std::string& path);

// Every error is an InputError naming the file and the field.
// load_graph_file reads either format (a chain file through graph_file_from_chains).
GraphFile read_graph_file(const nlohmann::json& j, const std::string& file);
GraphFile load_graph_file(const std::string& path);
GraphMechanism load_graph_mechanism(const std::string& path);
GraphMechanism read_graph_mechanism(const nlohmann::json& j, const std::string& file);

// A file in the graph format has "bodies" and no "chains".
bool is_graph_mechanism(const nlohmann::json& j);

// "weld", "point" (or "spherical"), "revolute", "universal", "prismatic", "planar".
bool parse_cut_kind(const std::string& name, CutKind& kind);
const char* cut_kind_name(CutKind kind);
// What row k of a cut of this kind holds (graph_mechanism.hpp's table), e.g.
// "x" (the offset along x_a), "rot z", "x_a.z_b".
const char* cut_row_name(CutKind kind, int row);

}  // namespace loopsim
