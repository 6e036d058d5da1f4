// The actuator law of a scene (assets/scenes/): a digital controller
// sampled at a fixed control period and held in between (zero-order hold).
//   pd:   tau_i = Kp (r_i(t_k) - q_i(t_k)) - Kd qdot_i(t_k),
//         r_i(t) = q_home_i + amplitude_i sin(2 pi f t + phase_i)
//   csv:  tau(t_k) from a torque history, the last row with t <= t_k
//   constant: tau_i = effort_i (held; `loopsim view`'s manual sliders)
//   none: tau = 0
#pragma once

#include <string>
#include <vector>

namespace loopsim {

struct ActuatorLaw {
  enum class Kind { None, Pd, Csv, Constant } kind = Kind::None;
  double period = 1e-3;  // control period, s
  // pd
  double kp = 0.0, kd = 0.0;
  std::vector<double> offset;     // reference offset, default the home actuated values
  std::vector<double> amplitude;  // per actuator
  std::vector<double> phase;      // per actuator, rad
  double frequency = 0.0;         // Hz
  // constant
  std::vector<double> constant;   // per actuator, N or N m
  // csv
  std::string csv_file;
  std::vector<double> csv_t;                 // row times, increasing
  std::vector<std::vector<double>> csv_tau;  // one row per time

  double reference(int i, double t) const;
  // Effort of actuator i at control instant t for state (q_i, qd_i).
  double effort(int i, double t, double q, double qd) const;
};

}  // namespace loopsim
