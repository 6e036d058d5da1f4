// Stepping a graph mechanism (graph_mechanism.hpp) with the general path's
// minimal-coordinate dynamics (sim/algorithm/graph_*.hpp), the general form of
// the paper's simulation loop (section 4.3): the state is every tree
// coordinate q and the independent rates qd_a (the others follow from
// qd = G qd_a, so the rate constraint A qd = 0 holds by construction);
// classical RK4 on y = (q, qd_a), or rk45 (Dormand-Prince with error control,
// dormand_prince.hpp) to an absolute tolerance, under efforts held over the
// step, then a Newton projection of the dependent coordinates onto Phi(q) = 0
// (the independent ones held), the counterpart of the fast path's projection.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "sim/algorithm/graph_assembly.hpp"
#include "sim/algorithm/graph_dynamics.hpp"
#include "sim/algorithm/graph_partition.hpp"
#include "sim/model/error.hpp"
#include "sim/step/dormand_prince.hpp"

namespace loopsim {

class GraphSimulator {
 public:
  // q0 need not close the loops: it is projected (the independent
  // coordinates held) and refused with SimulationError where that fails.
  // home_targets (GraphFile's, from a chain-format file) first move every
  // joint towards them (graph_reach_targets).
  GraphSimulator(GraphMechanism g, const Eigen::Vector3d& gravity, double dt, Eigen::VectorXd q0,
                 GraphSettings settings = {}, const std::vector<GraphCut>& home_targets = {})
      : g_(std::move(g)), gravity_(gravity), dt_(dt), d_(make_graph_data(g_, settings)), q_(std::move(q0)) {
    validate(g_);
    if (q_.size() != g_.coordinates()) throw InputError("graph mechanism '" + g_.name + "': q0 has the wrong size");
    if (!home_targets.empty()) graph_reach_targets(g_, home_targets, q_);
    graph_positions(g_, d_, q_);
    graph_constraints(g_, d_, false);
    graph_constraint_rank(d_);
    if (d_.dof <= 0)
      throw InputError("graph mechanism '" + g_.name + "': field 'loops': the mechanism cannot move: " +
                       std::to_string(d_.n) + " joints, " + std::to_string(d_.rank) + " independent closure rows");
    graph_partition(g_, d_);
    project(false);
    check_rank_at_home();
    if (const int j = joint_out_of_range(); j >= 0)
      throw InputError("graph mechanism '" + g_.name + "': field 'range': joint '" + g_.joints[j].name +
                       "' is at " + std::to_string(q_[j]) + " at the assembled home, outside its range [" +
                       std::to_string(g_.joints[j].lower) + ", " + std::to_string(g_.joints[j].upper) + "]");
    qd_a_.setZero(d_.dof);
    tau_.setZero(g_.coordinates());
  }

  // The independent rates (d().indep's joints), rad/s or m/s.
  void set_independent_rates(const Eigen::VectorXd& qd_a) { qd_a_ = qd_a; }

  // Rates from some joints' (joint index, rate): the closed rates qd = G qd_a
  // that match them and have the least Euclidean norm over all joints,
  //   min |G qd_a|^2  subject to  (G qd_a)_given = rates_given,
  // from its KKT system. InputError where the given rates are more than the
  // freedoms or contradict the closure (the system is singular).
  void set_joint_rates(const std::vector<std::pair<int, double>>& given) {
    graph_kinematics(g_, d_, q_, Eigen::VectorXd::Zero(d_.dof));
    const int f = d_.dof, k = static_cast<int>(given.size());
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(f + k, f + k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(f + k);
    K.topLeftCorner(f, f) = d_.G.transpose() * d_.G;
    for (int i = 0; i < k; ++i) {
      K.block(f + i, 0, 1, f) = d_.G.row(given[i].first);
      K.block(0, f + i, f, 1) = d_.G.row(given[i].first).transpose();
      rhs[f + i] = given[i].second;
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (k > f || !lu.isInvertible())
      throw InputError("graph mechanism '" + g_.name + "': " + std::to_string(k) +
                       " given joint rates do not fit its " + std::to_string(f) + " degrees of freedom here");
    qd_a_ = lu.solve(rhs).head(f);
  }

  double dt() const { return dt_; }

  // Off: the independent joints stay those chosen at the home pose (the
  // actuated ones first), as the fast path's "independent_joints": "actuated".
  void set_adaptive_partition(bool on) { adaptive_ = on; }

  // Steps with rk45 to the absolute tolerance tol (m, rad, m/s, rad/s) over
  // every dt instead of one rk4 step.
  void use_rk45(double tol) {
    rk45_tol_ = tol;
    dopri_.resize(g_.coordinates(), d_.dof);
  }
  bool rk45() const { return rk45_tol_ > 0.0; }
  long rk45_accepted() const { return rk45_accepted_; }
  long rk45_rejected() const { return rk45_rejected_; }

  // G at q() for the partition the next step uses (the adaptive partition
  // applied first): what a law that maps efforts through the rate map needs.
  const Eigen::MatrixXd& rate_map() {
    if (!partition_checked_) {
      if (adaptive_) repartition_if_ill_conditioned();
      else graph_rate_map(d_);
    }
    partition_checked_ = true;  // the next step() takes it as it is
    return d_.G;
  }

  // One step of dt under the tree efforts tau (n: one per joint, 0 for a passive one).
  void step(const Eigen::VectorXd& tau) {
    tau_ = tau;
    if (!partition_checked_ && adaptive_) repartition_if_ill_conditioned();  // else the step's own evaluation finds G
    partition_checked_ = false;
    Dopri5Result r;
    try {
      r = integrate();
    } catch (const SimulationError& e) {  // a singular A_p or I_aa inside the step: say when
      char at[64];
      std::snprintf(at, sizeof at, " (in the step from t = %.6f s)", time());
      throw SimulationError(e.what() + std::string(at));
    }
    if (!r.ok) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "rk45's step fell to %.3g s at t = %.6f s (tol %.3g): stiff or singular here",
                    r.h_last, time() + r.t_fail, rk45_tol_);
      throw SimulationError("graph mechanism '" + g_.name + "': " + buf);
    }
    if (!q_.allFinite() || !qd_a_.allFinite() || !(qd_a_.cwiseAbs().maxCoeff() <= kMaxRate)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "diverged in the step from t = %.6f s: %s", time(),
                    q_.allFinite() && qd_a_.allFinite() ? "an independent rate passed 1e6 rad/s or m/s"
                                                        : "the state is not finite");
      throw SimulationError("graph mechanism '" + g_.name + "': " + buf);
    }
    project(true);
    ++steps_;
  }

  // The first joint outside its range at q() (GraphJoint::lower, upper), or -1.
  int joint_out_of_range() const {
    for (int j = 0; j < g_.coordinates(); ++j)
      if (q_[j] < g_.joints[j].lower || q_[j] > g_.joints[j].upper) return j;
    return -1;
  }

  double time() const { return static_cast<double>(steps_) * dt_; }
  long partition_switches() const { return switches_; }
  long steps() const { return steps_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd_a() const { return qd_a_; }
  const GraphMechanism& mechanism() const { return g_; }
  // The workspace, for reading (and for evaluating at q(): step() expects
  // it to hold A at q() between steps).
  GraphData& data() { return d_; }
  // What the state shows: every tree rate (G qd_a), the energy, its kinetic
  // part and the largest |Phi| row, from one evaluation of the kinematics
  // and one of the mass matrix.
  struct Observation {
    Eigen::VectorXd qd;
    double energy = 0, kinetic = 0, closure = 0;  // J, J, m or rad
  };
  Observation observe() {
    Observation o;
    graph_kinematics(g_, d_, q_, qd_a_);
    o.closure = d_.m ? d_.phi.cwiseAbs().maxCoeff() : 0.0;
    o.qd = d_.G * qd_a_;
    o.energy = graph_energy(g_, d_, gravity_, q_, o.qd);  // d_.M at q_
    o.kinetic = 0.5 * o.qd.dot(d_.M * o.qd);
    return o;
  }
  Eigen::VectorXd rates() { return observe().qd; }
  double energy() { return observe().energy; }
  double kinetic_energy() { return observe().kinetic; }
  double closure() { return observe().closure; }

 private:
  // The closure's rank at the assembled home against its rank nearby (the
  // home moved by 1e-4 rad or m per joint, a fixed pattern): where it is
  // lower at home, the pose is isolated or locked (a four-bar folded flat
  // at its change point, a Delta whose crank lines meet) and is refused
  // with SimulationError naming both ranks. Otherwise the rank and the
  // partition are those of the assembled home.
  void check_rank_at_home() {
    auto rank_at = [&](const Eigen::VectorXd& q) {
      graph_positions(g_, d_, q);
      graph_constraints(g_, d_, false);
      graph_constraint_rank(d_);
      return d_.rank;
    };
    Eigen::VectorXd near = q_;
    for (int j = 0; j < near.size(); ++j) near[j] += 1e-4 * (1.0 + 0.37 * ((j * 7) % 5));
    const int nearby = rank_at(near), at_home = rank_at(q_);
    if (at_home < nearby)
      throw SimulationError("graph mechanism '" + g_.name + "': the loop closure's rank drops at the home pose (" +
                            std::to_string(at_home) + " of " + std::to_string(d_.m) + " rows there, " +
                            std::to_string(nearby) + " nearby): an isolated or locked assembly, not run");
    d_.partitioned = false;
    graph_partition(g_, d_);
  }

  // The adaptive partition: where A_p of the current independent joints is
  // ill-conditioned (a singularity of those joints ahead: G grows without
  // bound), the joints a pivoted QR of A picks first become the dependent
  // ones where their A_p is at least twice as well conditioned; the
  // independent rates are read off the closed rates, so the state does not
  // change.
  // Between steps d_ holds A at q_ (the projection, observe() and
  // set_joint_rates leave it so): one LU of A_p gives its condition and G.
  void repartition_if_ill_conditioned() {
    graph_rate_map(d_);
    recheck_rcond_ = std::min(kSwitchRcond, std::max(recheck_rcond_, 0.25 * d_.rcond_p));  // back up as it recovers
    if (d_.rcond_p >= recheck_rcond_) return;
    const double current = d_.rcond_p;
    const Eigen::VectorXd qd = d_.G * qd_a_;
    std::vector<int> all(g_.coordinates());
    for (int j = 0; j < g_.coordinates(); ++j) all[j] = j;
    graph_rows_cols(d_, all, A_all_);
    d_.qr.compute(A_all_);
    const auto& perm = d_.qr.colsPermutation().indices();
    std::vector<int> dep(perm.data(), perm.data() + d_.rank), indep;
    std::sort(dep.begin(), dep.end());
    for (int j = 0; j < g_.coordinates(); ++j)
      if (!std::binary_search(dep.begin(), dep.end(), j)) indep.push_back(j);
    // Switch only to a set at least twice as well conditioned; otherwise look
    // again when this one has lost half of its condition (no switching back
    // and forth between sets alike, as where A's columns differ in scale and
    // the best set's rcond is below kSwitchRcond too).
    double candidate = 0.0;
    if (dep != d_.dep) {
      graph_rows_cols(d_, dep, A_candidate_);
      lu_candidate_.compute(A_candidate_);
      candidate = lu_candidate_.rcond();
    }
    if (!(candidate > 2.0 * current)) {
      recheck_rcond_ = 0.5 * current;  // d_'s G and lu_p stay those of the partition kept
      return;
    }
    d_.dep = dep;
    d_.indep = indep;
    for (size_t i = 0; i < indep.size(); ++i) qd_a_[static_cast<Eigen::Index>(i)] = qd[indep[i]];
    recheck_rcond_ = std::min(kSwitchRcond, 0.5 * candidate);
    graph_rate_map(d_);  // G of the new partition, for a law that reads it before the step
    ++switches_;
  }

  // dt by rk4 (one step) or rk45 on (q, qd_a), the partition held.
  Dopri5Result integrate() {
    if (rk45()) {
      return step_rk45();
    } else {
      for (int s = 0; s < 4; ++s) {
        static constexpr double kStage[4] = {0.0, 0.5, 0.5, 1.0};
        q_stage_ = q_;
        qd_stage_ = qd_a_;
        if (s > 0) {
          q_stage_.noalias() += (kStage[s] * dt_) * kq_[s - 1];
          qd_stage_.noalias() += (kStage[s] * dt_) * kv_[s - 1];
        }
        graph_forward_dynamics(g_, d_, gravity_, q_stage_, qd_stage_, tau_);
        kq_[s].noalias() = d_.G * qd_stage_;
        kv_[s] = d_.qdd_a;
      }
      q_.noalias() += (dt_ / 6.0) * (kq_[0] + 2.0 * kq_[1] + 2.0 * kq_[2] + kq_[3]);
      qd_a_.noalias() += (dt_ / 6.0) * (kv_[0] + 2.0 * kv_[1] + 2.0 * kv_[2] + kv_[3]);
    }
    return Dopri5Result{};  // ok
  }

  // dt by rk45 on (q, qd_a), the partition held over the interval.
  Dopri5Result step_rk45() {
    auto deriv = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd_a, Eigen::VectorXd& qdot,
                     Eigen::VectorXd& qdd_a) {
      graph_forward_dynamics(g_, d_, gravity_, q, qd_a, tau_);
      qdot.noalias() = d_.G * qd_a;
      qdd_a = d_.qdd_a;
    };
    const Dopri5Result r = dopri5_integrate(
        dopri_, q_, qd_a_, dt_, rk45_tol_, deriv, [](const auto&, const auto&, const auto&) { return 0.0; },
        [] { return false; });
    rk45_accepted_ += r.accepted;
    rk45_rejected_ += r.rejected;
    return r;
  }

  static constexpr double kSwitchRcond = 0.1;  // of A_p: below it the partition is chosen again
  static constexpr double kMaxRate = 1e6;      // rad/s or m/s: beyond it the integration has diverged

  // Newton on the dependent joints; `after_step`: in step(), else the assembly.
  void project(bool after_step) {
    const GraphClosureResult r = graph_close_loops(g_, d_, q_);
    if (r.converged) return;
    char buf[160];
    if (after_step)
      std::snprintf(buf, sizeof buf, "the loops do not close after the step from t = %.6f s (residual %.3g)", time(),
                    r.residual);
    else
      std::snprintf(buf, sizeof buf, "no assembly from the joints' home guesses (closest residual %.3g)", r.residual);
    throw SimulationError("graph mechanism '" + g_.name + "': " + buf);
  }

  GraphMechanism g_;
  Eigen::Vector3d gravity_;
  double dt_;
  GraphData d_;
  Eigen::VectorXd q_, qd_a_, tau_, q_stage_, qd_stage_;
  Eigen::VectorXd kq_[4], kv_[4];
  Eigen::MatrixXd A_all_;  // the independent rows of A, every column (the adaptive partition)
  Eigen::MatrixXd A_candidate_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_candidate_;
  double recheck_rcond_ = kSwitchRcond;  // A_p's rcond below which another partition is sought
  long steps_ = 0, switches_ = 0;
  double rk45_tol_ = 0.0;  // 0: rk4
  bool partition_checked_ = false;  // rate_map() has found G at q_ (and run the adaptive partition) since the last step
  bool adaptive_ = true;            // set_adaptive_partition
  Dopri5States<Eigen::VectorXd, Eigen::VectorXd> dopri_;
  long rk45_accepted_ = 0, rk45_rejected_ = 0;
};

}  // namespace loopsim
