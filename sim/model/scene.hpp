// A scene: one complete experiment on a mechanism (assets/scenes/):
// the mechanism, gravity, initial state, actuator law, duration and the
// default solver settings. Read from assets/scenes/<name>.json.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/actuator.hpp"
#include "sim/model/data.hpp"
#include "sim/model/mechanism.hpp"
#include "sim/model/ode_settings.hpp"
#include "sim/model/render_settings.hpp"

namespace loopsim {

enum class Integrator { Euler, SymplecticEuler, Heun, Bs3, Rk4, Rk45 };

// What a run does when a check fails (an energy defect, a joint outside its range).
enum class Policy { Stop, Warn, Ignore };

struct SolverSettings {
  Method method = Method::Ictm;
  Integrator integrator = Integrator::Rk4;
  double dt = 1e-3;
  bool projection = true;
  bool adaptive_partition = true;  // independent joints may leave the actuated ones (partition.hpp)
  // Search another partition when max|G_a^p| exceeds `partition_search` x its
  // value at the start (or at the last switch); return to the actuated joints
  // when theirs is below `partition_return` x the start value again. At 3 and
  // 1.5 fixed-step rk4 keeps its smooth-region accuracy through the switches
  // (README, "Independent coordinates"); the earlier 8 and 4 lost 100x more.
  double partition_search = 3.0;
  double partition_return = 1.5;
  double ictm_rcond_min = 1e-6;
  double singular_rcond_min = 1e-10;
  double tol = 1e-9;                 // rk45: absolute error per step, positions (m, rad) and rates (m/s, rad/s)
  Policy on_defect = Policy::Stop;   // energy change of a step against its actuator work (simulator.hpp)
  double defect_max = 1e-2;          // a step's energy defect against the motion's energy (simulator.hpp)
  double balance_max = 0.0;          // the run's energy balance against it; 0: balance_limit's default
};

// The order of accuracy of a fixed-step integrator (rk45: its 5th order).
inline int integrator_order(Integrator i) {
  switch (i) {
    case Integrator::Euler: return 1;
    case Integrator::SymplecticEuler: return 1;
    case Integrator::Heun: return 2;
    case Integrator::Bs3: return 3;
    case Integrator::Rk4: return 4;
    case Integrator::Rk45: return 5;
  }
  return 1;
}

// The largest energy balance error a run may reach, relative to the motion's
// energy (simulator.hpp): solver.balance_max where set, else by the
// integrator's order p, c_p about 100 times the worst of the six reference
// scenes at dt = 1 ms and above the hard test scenes (docs/accuracy.md); rk45 1e3 tol / L (tol in m, L the
// mechanism's length), within [1e-9, 5e-2]. A pure number, like the balance.
inline double balance_limit(const SolverSettings& s, double length) {
  if (s.balance_max > 0.0) return s.balance_max;
  if (s.integrator == Integrator::Rk45) return std::clamp(1e3 * s.tol / length, 1e-9, 5e-2);
  const int p = integrator_order(s.integrator);
  return p == 1 ? 5e-2 : p == 2 ? 2e-3 : p == 3 ? 1e-3 : 1e-4;
}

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

Scene load_scene(const std::string& path);

// Names used on the command line and in files.
const char* method_name(Method m);
const char* integrator_name(Integrator i);
bool parse_method(const std::string& s, Method& m);
bool parse_integrator(const std::string& s, Integrator& i);
const char* policy_name(Policy p);
bool parse_policy(const std::string& s, Policy& p);

// Bounds that keep step counts and times far inside a double's and a long's
// range: a duration (and a control period) of at most 1e6 s, at most 1e9 steps.
constexpr double kMaxDuration = 1e6;
constexpr double kMaxSteps = 1e9;

// Checks that the integration step divides the control period (scenarios.md),
// is at most the duration and gives at most kMaxSteps steps, naming `what` (a
// field or a flag) in the error.
void check_step(const Scene& s, const std::string& what);

}  // namespace loopsim
