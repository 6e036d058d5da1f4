// The CSV of a graph scene's run (loopsim simulate, and render's
// trajectory.csv, one row per frame): t, every joint's coordinate and rate,
// each given actuated joint's effort, energy, work, closure, and with the
// ODE world its joint coordinates, closure and largest deviation. Each row
// is written whole or not at all.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/graph_mechanism.hpp"

namespace loopsim {

class GraphCsv {
 public:
  // efforts: the actuated joints whose effort columns the rows carry; ode:
  // the columns of the ODE world too (ode.<joint>, ode.closure, dev_q).
  GraphCsv(const std::string& path, const GraphMechanism& g, const std::vector<int>& efforts, bool ode);
  ~GraphCsv();
  GraphCsv(const GraphCsv&) = delete;
  GraphCsv& operator=(const GraphCsv&) = delete;
  // A non-finite cell is SimulationError, and the rows before it stay.
  // ode_q: the ODE world's coordinates at t (null without it).
  void row(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& tau, double e,
           double w, double closure, const Eigen::VectorXd* ode_q = nullptr, double ode_closure = 0.0);
  void flush();
  void close();

 private:
  std::string path_, text_, row_;
  int fd_;
  std::vector<int> efforts_;
};

}  // namespace loopsim
