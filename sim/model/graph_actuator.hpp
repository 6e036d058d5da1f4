// The actuator law of a graph scene (sim/io/graph_scene.hpp), evaluated at
// the start of every step and held over it (sim/step/graph_actuator_law.hpp):
//   none:     tau = 0
//   constant: tau_i = effort_i on the actuated joints (as given, never redistributed)
//   pd:       tau_i = kp (r_i(t) - q_i) - kd qdot_i on every actuated joint i,
//             r_i(t) = offset_i + amplitude_i sin(2 pi f t + phase_i), offset
//             by default the assembled home. With more actuated joints than
//             degrees of freedom (redundant actuation) these efforts are the
//             generalized forces T_a = [G_a^s]^T tau they make, distributed
//             back onto the actuated joints by the minimum weighted norm of
//             eqs 56-59 (graph_effort_distribution.hpp): the same motion, no
//             actuator fighting another.
// Per actuated joint, optional: effort limits [min, max] (the desired effort
// of eq 58 is their middle; and, where no weight is given, the weight is
// (2 / (max - min))^2, each actuator loaded by its share of its own range)
// and a weight (W's diagonal; larger loads that actuator less).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace loopsim {

struct GraphLaw {
  enum class Kind { None, Constant, Pd } kind = Kind::None;
  // Per tree joint (entries of passive joints unused).
  Eigen::VectorXd effort;                  // constant
  Eigen::VectorXd amplitude, phase;        // pd reference, rad or m, rad
  Eigen::VectorXd offset;                  // pd reference offset; empty or NaN: the assembled home
  double kp = 0.0, kd = 0.0, frequency = 0.0;
  Eigen::VectorXd limit_min, limit_max;    // empty: no limits
  Eigen::VectorXd weight;                  // W's diagonal per tree joint; 1 where not given

  bool has_limits() const { return limit_min.size() > 0; }
};

}  // namespace loopsim
