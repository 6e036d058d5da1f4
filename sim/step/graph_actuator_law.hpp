// The efforts of a graph scene's actuator law (sim/model/graph_actuator.hpp)
// at a GraphSimulator's state, with the effort distribution of redundant
// actuation (graph_effort_distribution.hpp, the paper's 4.2) where the
// actuated joints outnumber the degrees of freedom. Sized once; nothing is
// allocated per evaluation.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/algorithm/graph_effort_distribution.hpp"
#include "sim/model/graph_actuator.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {

class GraphEfforts {
 public:
  // home: the assembled home pose (the pd reference's default offset).
  GraphEfforts(const GraphMechanism& g, GraphLaw law, const Eigen::VectorXd& home, int dof)
      : law_(std::move(law)), name_(g.name) {
    const int n = g.coordinates();
    for (int j = 0; j < n; ++j)
      if (g.joints[j].actuated) act_.joints.push_back(j);
    const int ns = static_cast<int>(act_.joints.size());
    act_.weight.setOnes(ns);
    act_.desired.setZero(ns);
    for (int i = 0; i < ns; ++i) {
      const int j = act_.joints[i];
      if (law_.has_limits()) {
        act_.desired[i] = 0.5 * (law_.limit_min[j] + law_.limit_max[j]);
        act_.weight[i] = std::pow(2.0 / (law_.limit_max[j] - law_.limit_min[j]), 2);
      }
      if (law_.weight.size() == n && law_.weight[j] > 0.0) act_.weight[i] = law_.weight[j];
    }
    if (law_.offset.size() != n) law_.offset = home;
    for (int j = 0; j < n; ++j)
      if (std::isnan(law_.offset[j])) law_.offset[j] = home[j];  // a joint the scene's offset does not name
    redundant_ = ns > dof;
    tau_.setZero(n);
    pd_.setZero(ns);
    T_a_.setZero(dof);
    T_s_.setZero(ns);
  }

  // Whether the efforts are distributed (more actuated joints than DOF) under this law.
  bool distributes() const { return redundant_ && law_.kind == GraphLaw::Kind::Pd; }
  const std::vector<int>& actuated() const { return act_.joints; }
  GraphLaw::Kind kind() const { return law_.kind; }

  // tau (one per tree joint) at the simulator's state and time. Throws
  // SimulationError where distributed efforts cannot produce T_a there.
  const Eigen::VectorXd& evaluate(GraphSimulator& sim) {
    switch (law_.kind) {
      case GraphLaw::Kind::None: tau_.setZero(); break;
      case GraphLaw::Kind::Constant:
        for (int j : act_.joints) tau_[j] = law_.effort[j];
        break;
      case GraphLaw::Kind::Pd: evaluate_pd(sim); break;
    }
    for (size_t i = 0; i < act_.joints.size(); ++i) {
      const int j = act_.joints[i];
      if (law_.has_limits()) {
        const double half = 0.5 * (law_.limit_max[j] - law_.limit_min[j]);
        const double used = std::abs(tau_[j] - 0.5 * (law_.limit_max[j] + law_.limit_min[j])) / half;
        peak_use_ = std::max(peak_use_, used);
        if (used > 1.0) ++beyond_limits_;
      }
    }
    return tau_;
  }

  // Largest |effort - middle| / half range over the run (0 without limits),
  // and the evaluations with an effort outside its limits.
  double peak_limit_use() const { return peak_use_; }
  long beyond_limits() const { return beyond_limits_; }
  double last_rcond() const { return rcond_; }

 private:
  void evaluate_pd(GraphSimulator& sim) {
    const Eigen::MatrixXd& G = sim.rate_map();
    const Eigen::VectorXd& q = sim.q();
    const double t = sim.time(), w = 2.0 * M_PI * law_.frequency;
    const int ns = static_cast<int>(act_.joints.size());
    for (int i = 0; i < ns; ++i) {
      const int j = act_.joints[i];
      const double r = law_.offset[j] + law_.amplitude[j] * std::sin(w * t + law_.phase[j]);
      const double qd = G.row(j).dot(sim.qd_a());
      pd_[i] = law_.kp * (r - q[j]) - law_.kd * qd;
    }
    if (!redundant_) {
      for (int i = 0; i < ns; ++i) tau_[act_.joints[i]] = pd_[i];
      return;
    }
    T_a_.setZero();
    for (int i = 0; i < ns; ++i) T_a_.noalias() += pd_[i] * G.row(act_.joints[i]).transpose();  // eq 57
    rcond_ = graph_distribute_efforts(sim.data(), act_, T_a_, T_s_, work_);
    if (!(rcond_ > 0.0)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "at t = %.6f s the %d actuated joints cannot produce every generalized force "
                    "(their rows of G are rank deficient): no effort distribution", t, ns);
      throw SimulationError("graph mechanism '" + name_ + "': " + buf);
    }
    for (int i = 0; i < ns; ++i) tau_[act_.joints[i]] = T_s_[i];
  }

  GraphLaw law_;
  std::string name_;
  GraphActuation act_;
  bool redundant_ = false;
  Eigen::VectorXd tau_, pd_, T_a_, T_s_;
  GraphDistributionWork work_;
  double peak_use_ = 0.0, rcond_ = 1.0;
  long beyond_limits_ = 0;
};

}  // namespace loopsim
