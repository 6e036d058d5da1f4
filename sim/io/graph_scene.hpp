// A scene whose mechanism file is in the graph format (graph_io.hpp), for the
// general path: what `loopsim simulate` and `loopsim inspect` need to run it.
//
//   {"name": "crank-rocker-swing", "mechanism": "four_bar.json",
//    "duration": 2.0, "gravity": [0, -9.81, 0],
//    "initial": {"rates": {"crank.pin": 4.0}},
//    "actuator": {"law": "constant", "efforts": {"crank.pin": 0.3}},
//    "solver": {"dt": 0.001, "integrator": "rk4"}}
//
// Laws: none, constant {"efforts"}, pd {"kp", "kd", "reference": {"amplitude",
// "phase", "offset": "home" or per joint, "frequency"}}, each per actuated
// joint by name, with optional "limits" {"joint": [min, max]} and "weights"
// (sim/model/graph_actuator.hpp). Integrators: rk4, rk45 ("tol"). The other
// laws and integrators of a chain scene are refused by name.
#pragma once

#include <map>
#include <string>

#include "sim/io/graph_io.hpp"
#include "sim/model/graph_actuator.hpp"
#include "sim/model/scene.hpp"
#include "sim/model/solver.hpp"

namespace loopsim {

struct GraphScene {
  std::string name, file, description;
  GraphFile mechanism;
  std::string mechanism_file;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double duration = 1.0, dt = 1e-3;
  std::map<std::string, double> initial_rates;  // joint name -> rad/s or m/s
  GraphLaw law;
  Eigen::VectorXd efforts;                       // the constant law's, per tree joint (0 otherwise)
  std::string integrator = "rk4";
  double tol = 1e-9;                             // rk45's absolute tolerance
  Policy limits = Policy::Stop;                  // a joint leaving its range while running
  bool adaptive_partition = true;                // solver.independent_joints: "adaptive" or "actuated"
};

// Whether the scene file at `path` names a mechanism in the graph format
// (false for a chain mechanism; errors of either file are left to the loaders).
bool is_graph_scene(const std::string& path);

// Every error is an InputError naming the file and the field.
GraphScene load_graph_scene(const std::string& path);

// A chain-format scene (scene_file.hpp) as a graph scene, to run its
// mechanism on the general path (`loopsim simulate SCENE --path general`):
// the mechanism by graph_file_from_chains (joints "chain/joint"), the same
// gravity, duration, step and integrator, the pd law's gains and reference
// per actuated joint, the constant law's efforts, the actuated joints'
// initial rates. What the general path does not take is refused naming the
// scene's field: a csv law, a control period other than the step, a start
// other than the home pose, an integrator other than rk4 and rk45.
GraphScene graph_scene_from_chain_scene(const Scene& s);

}  // namespace loopsim
