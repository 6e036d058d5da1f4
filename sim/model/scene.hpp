// A scene: one complete experiment on a mechanism (assets/scenes/):
// the mechanism, gravity, initial state, actuator law, duration and the
// default solver settings (read by sim/io/scene_file.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/actuator.hpp"
#include "sim/model/mechanism.hpp"
#include "sim/model/ode_settings.hpp"
#include "sim/model/render_settings.hpp"
#include "sim/model/solver.hpp"

namespace loopsim {

struct InitialState {
  bool home = true;                          // start at the mechanism's home pose
  Pose pose;                                 // else this platform pose
  std::vector<double> actuated_positions;    // optional: move the actuated joints here (continuation)
  std::vector<double> actuated_velocities;   // default zero; passive rates follow from G_a^p
};

struct Scene {
  std::string file;
  std::string name;
  std::string description;
  MechanismDesc mechanism;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double duration = 1.0;
  InitialState initial;
  ActuatorLaw actuator;  // offsets default to the home actuated values (filled at assembly)
  bool offset_is_home = true;
  SolverSettings solver;
  Policy limits = Policy::Stop;  // a joint leaving its "range" while running
  OdeSettings ode;  // the ODE comparison world (ode_world.hpp), used only when asked for
  RenderSettings render;  // camera and overlay plots of `loopsim render`
};

// Bounds that keep step counts and times far inside a double's and a long's
// range: a duration (and a control period) of at most 1e6 s, at most 1e9 steps.
constexpr double kMaxDuration = 1e6;
constexpr double kMaxSteps = 1e9;

// Checks that the integration step divides the control period,
// is at most the duration and gives at most kMaxSteps steps, naming `what` (a
// field or a flag) in the error.
void check_step(const Scene& s, const std::string& what);

}  // namespace loopsim
