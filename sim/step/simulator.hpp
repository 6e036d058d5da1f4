// Simulator<N>: steps one scene with the minimal-coordinate forward dynamics.
// The model and workspace are built once; step() allocates nothing.
//
// One step (section 4.3): the chosen integrator advances (phi, phi_a_dot) by
// dt under the held effort tau (rk45: as many error-controlled steps as it
// needs, landing on t + dt); with projection on, the dependent joints are then
// put back on the loop-closure manifold by Newton; at a control instant
// t_k = k * period the actuator law then reads the new state and sets the
// effort held from t_k on (zero-order hold), so tau() at t_k is the effort
// applied from t_k to t_k+1.
//
// Checks after every step, each naming the time (SimulationError, exit 3;
// simulator_checks.hpp):
//   - divergence: a state, rate or effort that is not finite or beyond
//     kMaxRate;
//   - the energy defect: E(t_k+1) - E(t_k) - W_k, the energy change of a step
//     against the work done in it (exact for a held effort, since the model
//     has no other non-conservative force), relative to the motion's own
//     energy M = the largest kinetic energy so far + the work of the step;
//     above solver.defect_max the step is wrong whatever the condition
//     numbers say. A step through a type-2 singularity loses 1e-2 and more;
//   - the energy balance of the run: E(t_k) - E(0) - W(0, t_k) against the
//     motion's energy of the run (the largest kinetic energy + the sum of
//     |W_k|), above solver.balance_max (by default what the integrator's
//     order keeps at dt: balance_limit, scene.hpp). Both checks
//     stop, warn or are ignored by solver.on_defect, and both are pure
//     numbers: a change of units, frames or chain order changes only
//     round-off in them;
//   - joint ranges: a joint whose "range" limits the motion leaving it
//     (scene "limits": stop, warn, ignore).
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "sim/algorithm/assembly.hpp"
#include "sim/algorithm/loop_closure.hpp"
#include "sim/algorithm/observables.hpp"
#include "sim/algorithm/partition.hpp"
#include "sim/model/error.hpp"
#include "sim/model/scene.hpp"
#include "sim/pack/chain_pack.hpp"
#include "sim/step/dormand_prince.hpp"
#include "sim/step/integrators.hpp"

namespace loopsim {

template <int N>
class Simulator {
 public:
  // simd: the chain pack's instruction set, used if the chains are alike.
  explicit Simulator(const Scene& scene, PackIsa simd = widest_pack_isa());

  void step();
  double time() const { return static_cast<double>(steps_) * scene_.solver.dt; }
  long steps() const { return steps_; }
  void observe(Snapshot& s);

  const Model<N>& model() const { return model_; }
  Data<N>& data() { return data_; }
  const Scene& scene() const { return scene_; }
  const PhiVector<N>& phi() const { return phi_; }
  const JointVector<N>& qd_a() const { return qd_; }
  const JointVector<N>& tau() const { return tau_; }
  const JointVector<N>& q_home() const { return q_home_; }
  const ConstraintSettings& constraint_settings() const { return cs_; }
  double work() const { return work_; }
  long fallbacks() const { return data_.fallbacks; }
  double worst_rcond_chain() const { return worst_rcond_chain_; }
  double worst_rcond_mech() const { return worst_rcond_mech_; }
  int projection_iterations_max() const { return proj_iter_max_; }
  long partition_switches() const { return switches_; }
  bool independent_is_actuated() const { return data_.indep == actuated_partition_; }
  // Checks that warned instead of stopping (Policy::Warn), and the largest defect seen.
  struct Warnings {
    long defect_steps = 0, limit_steps = 0, balance_steps = 0;
    std::string first_defect, first_limit, first_balance;  // each with its time
  };
  const Warnings& warnings() const { return warnings_; }
  double defect_worst() const { return defect_worst_; }
  double balance_worst() const { return balance_worst_; }
  long rk45_accepted() const { return rk45_accepted_; }
  long rk45_rejected() const { return rk45_rejected_; }
  // Rates of the actuated joints, whatever the independent ones are.
  JointVector<N> actuated_rates() {
    if (independent_is_actuated()) return qd_;
    const PhiVector<N>& pd = full_rates();
    JointVector<N> v;
    for (int r = 0; r < N; ++r) v[r] = pd[Model<N>::phi_index(r, model_.chains[r].actuated)];
    return v;
  }

  // An external wrench on the platform (platform_wrench.hpp), acting from the
  // next step on; its work is counted in work() with the actuators'.
  void set_platform_wrench(const PlatformWrench& w) { wrench_ = w; }
  const PlatformWrench& platform_wrench() const { return wrench_; }
  // A new actuator law (loopsim view's tuning), read from the next control
  // instant on: at a control instant itself (t = 0, or paused after a period)
  // the effort held from now is the new law's, as if the scene had it from the
  // start; between instants the held effort stays until the next one. The
  // control period stays the scene's (the grid of instants does not move).
  void set_actuator_law(const ActuatorLaw& law) {
    const double period = scene_.actuator.period;
    scene_.actuator = law;
    scene_.actuator.period = period;
    steps_per_control_ = law.kind == ActuatorLaw::Kind::None ? 1 : std::lround(period / scene_.solver.dt);
    if (steps_ % steps_per_control_ == 0) update_control();
  }

  // Sets the state (phi consistent with closure, actuated rates); for tests.
  void set_state(const PhiVector<N>& phi, const JointVector<N>& qd_a) { phi_ = phi; qd_ = qd_a; }

 private:
  void derivative(const PhiVector<N>& phi, const JointVector<N>& qd, PhiVector<N>& phid, JointVector<N>& qdd);
  void assemble();
  JointVector<N> actuated(const PhiVector<N>& phi) const {
    JointVector<N> q;
    for (int r = 0; r < N; ++r) q[r] = phi[Model<N>::phi_index(r, model_.chains[r].actuated)];
    return q;
  }
  [[noreturn]] void fail(const std::string& what) const;
  // "condition number of [G_u^a] X, chain Jacobians Y" of the last evaluation
  std::string conditioning() const {
    char buf[96];
    std::snprintf(buf, sizeof buf, "condition number of %s %.3g, chain Jacobians %.3g",
                  cs_.method == Method::Ictm && !data_.fell_back ? "[G_u^a]" : "[A]", 1.0 / data_.rcond_mech,
                  1.0 / data_.rcond_chain_min);
    return buf;
  }
  std::string at_time(const char* what) const {
    char buf[48];
    std::snprintf(buf, sizeof buf, "t = %.6f s: ", stage_time_);
    return buf + std::string(what);
  }
  // Rates of all joints at the current state (HOCM, the current partition).
  const PhiVector<N>& full_rates() {
    open_chain_positions(model_, data_, phi_);
    hocm_first_order(model_, data_);
    dependent_rates(model_, data_, qd_);
    return data_.phid;
  }
  void update_control() {
    const JointVector<N> q = actuated(phi_);
    const JointVector<N> v = actuated_rates();
    for (int i = 0; i < N; ++i) tau_[i] = scene_.actuator.effort(i, time(), q[i], v[i]);
    if (!tau_.allFinite() || tau_.cwiseAbs().maxCoeff() > kMaxEffort) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "diverged: the actuator effort reached %.3g (N or N m; bound %.0e)",
                    tau_.cwiseAbs().maxCoeff(), kMaxEffort);
      fail(buf);
    }
  }
  // The work of the external wrench between two states (0 when none acts).
  double wrench_work(const PhiVector<N>& from, const PhiVector<N>& to) {
    if (!wrench_.active()) return 0.0;
    auto point = [&](const PhiVector<N>& phi) {
      chain_frames<double, N>(model_.chains[0], phi.template segment<N>(0), frames_scratch_);
      return Eigen::Vector3d(frames_scratch_.o_P + frames_scratch_.R_P * wrench_.point);
    };
    return wrench_.force.dot(point(to) - point(from));
  }
  void check_divergence();
  void check_defect(double e_now, double ke_now);
  void check_balance(double e_now);
  // What a step or run may get wrong in J by round-off of energies of size |e|.
  static double roundoff(double e) { return 1e4 * std::numeric_limits<double>::epsilon() * std::abs(e); }
  // An energy error beyond its round-off, relative to the motion's energy
  // (0 within round-off, infinite where nothing moves and it is beyond).
  // A first-order step from rest adds energy of the order of the kinetic
  // energy it builds: after k steps both checks allow 1/k of the motion's more.
  double start_allowance() const {
    return integrator_order(scene_.solver.integrator) == 1 ? 1.0 / static_cast<double>(steps_) : 0.0;
  }
  static double relative(double error, double roundoff, double motion) {
    const double beyond = std::abs(error) - roundoff;
    if (!(beyond > 0.0)) return error == error ? 0.0 : std::numeric_limits<double>::infinity();
    return motion > 0.0 ? beyond / motion : std::numeric_limits<double>::infinity();
  }
  void check_limits();
  // Moves phi_a away from a singularity of the current choice (partition.hpp).
  void update_partition();
  void set_partition(const std::array<int, N>& p) {
    const PhiVector<N> pd = full_rates();
    data_.indep = p;
    for (int r = 0; r < N; ++r) qd_[r] = pd[Model<N>::phi_index(r, p[r])];
    ++switches_;
  }

  static constexpr double kMaxRate = 1e6;        // rad/s or m/s: beyond it the integration has diverged
  static constexpr double kMaxEffort = 1e12;     // N or N m

  Scene scene_;
  Model<N> model_;
  Data<N> data_;
  ConstraintSettings cs_;
  IntegratorWorkspace<N> work_space_;
  Dopri5Workspace<N> dopri_;
  PlatformWrench wrench_;
  ChainFrames<double, N> frames_scratch_;
  PhiVector<N> phi_before_;
  long rk45_accepted_ = 0, rk45_rejected_ = 0;
  // energy defect bookkeeping: the energy at the start of the step, from its first evaluation
  double e_stage1_ = 0.0, ke_stage1_ = 0.0;
  double e_prev_ = 0.0, ke_prev_ = 0.0, w_prev_ = 0.0;
  bool have_prev_ = false;
  bool first_eval_ = false;  // the next evaluation is the step's first, at its start
  double e0_ = 0.0;        // J: E(0)
  double ke_peak_ = 0.0;   // J: the largest kinetic energy at a step's end so far
  double work_abs_ = 0.0;  // J: sum of |W_k| so far
  double force_g_ = 0.0;   // N: m |g|, the mechanism's weight
  long balance_checked_ = -1;  // the step whose end state the balance was last checked at
  long defect_checked_ = -1;   // likewise the energy defect
  double defect_worst_ = 0.0, balance_worst_ = 0.0;
  Warnings warnings_;
  PhiVector<N> phi_;
  JointVector<N> qd_, tau_, q_home_;
  long steps_ = 0;
  long steps_per_control_ = 1;
  double work_ = 0.0;
  double worst_rcond_chain_ = 1.0, worst_rcond_mech_ = 1.0;
  int proj_iter_max_ = 0;
  double stage_time_ = 0.0;
  std::array<int, N> actuated_partition_;
  double g_home_ = 1.0;       // max |G_a^p| at the start, actuated partition
  double g_last_ = 0.0;       // max |G_a^p| at the start of the last step
  double g_search_ = 0.0;     // next search when g_last_ exceeds this
  long switches_ = 0;
};

template <int N>
Simulator<N>::Simulator(const Scene& scene, PackIsa simd)
    : scene_(scene), model_(build_model<N>(scene_.mechanism, pack_kernels<N>(simd))), data_(model_) {
  model_.desc = &scene_.mechanism;
  cs_.method = scene_.solver.method;
  cs_.ictm_rcond_min = scene_.solver.ictm_rcond_min;
  cs_.singular_rcond_min = scene_.solver.singular_rcond_min;
  check_step(scene_, scene_.file + ": field 'solver.dt'");
  actuated_partition_ = data_.indep;
  if (scene_.actuator.kind != ActuatorLaw::Kind::None)
    steps_per_control_ = std::lround(scene_.actuator.period / scene_.solver.dt);
  assemble();
  update_control();  // the effort held over the first control period
}

template <int N>
void Simulator<N>::fail(const std::string& what) const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "t = %.6f s: ", stage_time_);
  throw SimulationError(scene_.file + ": " + buf + what);
}

template <int N>
void Simulator<N>::derivative(const PhiVector<N>& phi, const JointVector<N>& qd, PhiVector<N>& phid,
                              JointVector<N>& qdd) {
  forward_dynamics(model_, data_, cs_, scene_.gravity, phi, qd, tau_, &wrench_);
  if (&phi == &phi_) g_last_ = rate_map_size(model_, data_);
  if (first_eval_) {  // the first evaluation of a step: its start
    first_eval_ = false;
    ke_stage1_ = 0.5 * qd.dot(data_.I_aa * qd);
    e_stage1_ = ke_stage1_ + potential_energy(model_, data_, scene_.gravity);
  }
  if (!phi.allFinite() || !qd.allFinite()) fail("diverged: the state is not finite");
  if (data_.rcond_chain_min < worst_rcond_chain_) worst_rcond_chain_ = data_.rcond_chain_min;
  if (data_.rcond_mech < worst_rcond_mech_ || !(data_.rcond_mech == data_.rcond_mech)) worst_rcond_mech_ = data_.rcond_mech;
  if (!(data_.rcond_mech >= cs_.singular_rcond_min)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the mechanism is singular: %s matrix has condition number %.3g (reciprocal %.3g < %.3g)",
                  cs_.method == Method::Ictm && !data_.fell_back ? "[G_u^a]" : "[A]", 1.0 / data_.rcond_mech,
                  data_.rcond_mech, cs_.singular_rcond_min);
    fail(buf);
  }
  if (!data_.qdd_a.allFinite()) fail("diverged: the accelerations are not finite");
  phid = data_.phid;
  qdd = data_.qdd_a;
}

template <int N>
void Simulator<N>::update_partition() {
  if (!scene_.solver.adaptive_partition) return;
  if (!independent_is_actuated()) {
    // back to the actuated joints as soon as they are well conditioned again
    const std::array<int, N> current = data_.indep;
    open_chain_positions(model_, data_, phi_);
    data_.indep = actuated_partition_;
    const double g_act = partition_score(model_, data_);
    data_.indep = current;
    if (g_act < scene_.solver.partition_return * g_home_) {
      set_partition(actuated_partition_);
      g_search_ = scene_.solver.partition_search * g_home_;
      return;
    }
  }
  if (!(g_last_ > g_search_)) return;
  open_chain_positions(model_, data_, phi_);
  const std::array<int, N> current = data_.indep;
  const double g_now = partition_score(model_, data_);
  const double g_best = best_partition(model_, data_);
  const std::array<int, N> best = data_.indep;
  data_.indep = current;
  if (g_best < 0.5 * g_now) {
    set_partition(best);
    g_search_ = scene_.solver.partition_search * std::max(g_best, g_home_);
  } else {
    g_search_ = 2.0 * g_now;  // nothing better here: look again when it is twice as bad
  }
}

template <int N>
void Simulator<N>::step() {
  stage_time_ = time();
  update_partition();
  const JointVector<N> q_before = actuated(phi_);
  if (wrench_.active()) phi_before_ = phi_;
  first_eval_ = true;
  auto deriv = [this](const PhiVector<N>& p, const JointVector<N>& v, PhiVector<N>& pd, JointVector<N>& a) {
    derivative(p, v, pd, a);
  };
  if (scene_.solver.integrator == Integrator::Rk45) {
    // The energy balance of every step, from the evaluation at its new state
    // (already done: it is the next step's first stage), to tol / L times the
    // energy of the mechanism's weight over its length and of the motion.
    double e_old = std::numeric_limits<double>::quiet_NaN();  // E at the step's start: its first stage's
    double e_new = 0.0;
    const double tol_energy =
        scene_.solver.tol / model_.length * (force_g_ * model_.length + ke_peak_ + std::max(ke_prev_, ke_stage1_) + work_abs_);
    auto energy_check = [&](const PhiVector<N>& p_old, const PhiVector<N>& p_new, const JointVector<N>& v_new) {
      if (e_old != e_old) e_old = e_stage1_;
      e_new = 0.5 * v_new.dot(data_.I_aa * v_new) + potential_energy(model_, data_, scene_.gravity);
      const double w = tau_.dot(actuated(p_new) - actuated(p_old)) + wrench_work(p_old, p_new);
      const double defect = e_new - e_old - w;
      return defect == 0.0 ? 0.0 : std::abs(defect) / (tol_energy + roundoff(e_new) + roundoff(e_old));
    };
    const Dopri5Result res = dopri5_advance<N>(dopri_, phi_, qd_, scene_.solver.dt, scene_.solver.tol, deriv,
                                               energy_check, [&] {
                                                 e_old = e_new;
                                                 // the partition may move inside the interval too
                                                 g_last_ = rate_map_size(model_, data_);
                                                 const long before = switches_;
                                                 update_partition();
                                                 return switches_ != before;
                                               });
    rk45_accepted_ += res.accepted;
    rk45_rejected_ += res.rejected;
    if (!res.ok) {
      stage_time_ += res.t_fail;
      char buf[320];
      std::snprintf(buf, sizeof buf, "rk45 cannot meet --tol %.3g: the step fell to %.3g s (error %.3g x tol); %s",
                    scene_.solver.tol, res.h_last, res.err_last, conditioning().c_str());
      fail(buf);
    }
  } else {
    integrate_step<N>(scene_.solver.integrator, work_space_, phi_, qd_, scene_.solver.dt, deriv,
                      [this](const JointVector<N>& v, PhiVector<N>& pd) {
                        dependent_rates(model_, data_, v);
                        pd = data_.phid;
                      });
  }
  check_defect(e_stage1_, ke_stage1_);  // E(t_k) is known now: the check of the step before
  ++steps_;
  stage_time_ = time();
  check_divergence();
  if (scene_.solver.projection) {
    const ClosureResult res = project_to_closure(model_, data_, phi_);
    if (!res.converged) {
      char buf[96];
      char cond[128];
      std::snprintf(buf, sizeof buf, "loop-closure projection failed (residual %.3g of the mechanism's length); ",
                    res.residual);
      std::snprintf(cond, sizeof cond, "%s", conditioning().c_str());
      fail(buf + std::string(cond));
      fail(buf);
    }
    if (res.iterations > proj_iter_max_) proj_iter_max_ = res.iterations;
  }
  check_limits();
  w_prev_ = tau_.dot(actuated(phi_) - q_before) + (wrench_.active() ? wrench_work(phi_before_, phi_) : 0.0);
  work_ += w_prev_;
  work_abs_ += std::abs(w_prev_);
  if (steps_ % steps_per_control_ == 0) update_control();  // the effort held from t_k on
}

template <int N>
void Simulator<N>::observe(Snapshot& s) {
  s.t = time();
  s.q_a.resize(N);
  s.qd_a.resize(N);
  s.tau_a.resize(N);
  const JointVector<N> q = actuated(phi_);
  const JointVector<N> qd = actuated_rates();
  kinematics(model_, data_, cs_, phi_, qd_);
  for (int i = 0; i < N; ++i) {
    s.q_a[i] = q[i];
    s.qd_a[i] = qd[i];
    s.tau_a[i] = tau_[i];
  }
  fill_observables(model_, data_, scene_.gravity, s);
  s.work = work_;
  if (const char* what = non_finite_field(s)) fail(std::string("diverged: ") + what + " is not finite");
  // the last step's checks, which the next step would otherwise make
  if (steps_ > 0) check_defect(s.energy, s.energy - snapshot_potential(model_, scene_.gravity, s));
}

}  // namespace loopsim

// The definitions of the start state and of the checks.
#include "sim/step/simulator_assemble.hpp"
#include "sim/step/simulator_checks.hpp"
