// Simulator<N>: steps one scene with the minimal-coordinate forward dynamics.
// The model and workspace are built once; step() allocates nothing.
//
// One step (section 4.3): at a control instant t_k = k * period the actuator
// law reads the state and sets tau (held until the next instant); the chosen
// integrator advances (phi, phi_a_dot) by dt; with projection on, the
// dependent joints are then put back on the loop-closure manifold by Newton.
#pragma once

#include <cmath>
#include <string>

#include "sim/error.hpp"
#include "sim/integrators.hpp"
#include "sim/loop_closure.hpp"
#include "sim/observables.hpp"
#include "sim/partition.hpp"
#include "sim/scene.hpp"

namespace loopsim {

template <int N>
class Simulator {
 public:
  explicit Simulator(const Scene& scene);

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
  // Rates of all joints at the current state (HOCM, the current partition).
  const PhiVector<N>& full_rates() {
    open_chain_positions(model_, data_, phi_);
    hocm_first_order(model_, data_);
    dependent_rates(model_, data_, qd_);
    return data_.phid;
  }
  JointVector<N> actuated_rates() {
    if (independent_is_actuated()) return qd_;
    const PhiVector<N>& pd = full_rates();
    JointVector<N> v;
    for (int r = 0; r < N; ++r) v[r] = pd[Model<N>::phi_index(r, model_.chains[r].actuated)];
    return v;
  }
  void update_control() {
    const JointVector<N> q = actuated(phi_);
    const JointVector<N> v = actuated_rates();
    for (int i = 0; i < N; ++i) tau_[i] = scene_.actuator.effort(i, time(), q[i], v[i]);
  }
  // Moves phi_a away from a singularity of the current choice (partition.hpp).
  void update_partition();
  void set_partition(const std::array<int, N>& p) {
    const PhiVector<N> pd = full_rates();
    data_.indep = p;
    for (int r = 0; r < N; ++r) qd_[r] = pd[Model<N>::phi_index(r, p[r])];
    ++switches_;
  }

  static constexpr double kSearchFactor = 8.0;  // search when max|G| exceeds 8x its start value
  static constexpr double kReturnFactor = 4.0;  // return when the actuated choice is below 4x again

  Scene scene_;
  Model<N> model_;
  Data<N> data_;
  ConstraintSettings cs_;
  IntegratorWorkspace<N> work_space_;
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
Simulator<N>::Simulator(const Scene& scene)
    : scene_(scene), model_(build_model<N>(scene_.mechanism)), data_(model_) {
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
void Simulator<N>::assemble() {
  // Home pose: each chain's inverse kinematics from the mechanism file's seed.
  const MechanismDesc& md = scene_.mechanism;
  auto solve_pose = [&](const Pose& X, const std::string& field) {
    for (int r = 0; r < N; ++r) {
      JointVector<N> q;
      for (int j = 0; j < N; ++j) q[j] = md.chains[r].joints[j].seed;
      const ClosureResult res = solve_chain_ik(model_.chains[r], X, q);
      if (!res.converged)
        throw InputError(field + ": unreachable: chain '" + md.chains[r].name +
                         "' cannot reach the platform pose (residual " + std::to_string(res.residual) + ")");
      for (int j = 0; j < N; ++j) {
        const JointDesc& jd = md.chains[r].joints[j];
        if (q[j] < jd.lower || q[j] > jd.upper)
          throw InputError(field + ": unreachable: joint '" + md.chains[r].name + "." + jd.name + "' would be at " +
                           std::to_string(q[j]) + ", outside its range [" + std::to_string(jd.lower) + ", " +
                           std::to_string(jd.upper) + "]");
        phi_[Model<N>::phi_index(r, j)] = q[j];
      }
    }
  };
  solve_pose(model_.home, md.file + ": field 'home'");
  q_home_ = actuated(phi_);
  if (scene_.offset_is_home && scene_.actuator.kind == ActuatorLaw::Kind::Pd)
    scene_.actuator.offset.assign(q_home_.data(), q_home_.data() + N);
  if (!scene_.initial.home) solve_pose(scene_.initial.pose, scene_.file + ": field 'initial.pose'");
  if (!scene_.initial.actuated_positions.empty()) {
    // Continuation from the assembled pose keeps the assembly branch.
    const JointVector<N> q0 = actuated(phi_);
    const JointVector<N> q1 = Eigen::Map<const JointVector<N>>(scene_.initial.actuated_positions.data());
    const int n_sub = 50;
    for (int s = 1; s <= n_sub; ++s) {
      const JointVector<N> q = q0 + (q1 - q0) * (static_cast<double>(s) / n_sub);
      for (int r = 0; r < N; ++r) phi_[Model<N>::phi_index(r, model_.chains[r].actuated)] = q[r];
      if (!project_to_closure(model_, data_, phi_).converged)
        throw InputError(scene_.file + ": field 'initial.actuated_positions': unreachable: the loops do not close");
    }
  }
  qd_ = Eigen::Map<const JointVector<N>>(scene_.initial.actuated_velocities.data());
  kinematics(model_, data_, cs_, phi_, qd_);
  g_home_ = std::max(1.0, data_.G_ap.cwiseAbs().maxCoeff());
  g_last_ = data_.G_ap.cwiseAbs().maxCoeff();
  g_search_ = kSearchFactor * g_home_;
  if (!(data_.rcond_mech >= cs_.singular_rcond_min)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "the initial configuration is singular (reciprocal condition %.3g)", data_.rcond_mech);
    throw InputError(scene_.file + ": field 'initial': " + buf);
  }
}

template <int N>
void Simulator<N>::derivative(const PhiVector<N>& phi, const JointVector<N>& qd, PhiVector<N>& phid,
                              JointVector<N>& qdd) {
  forward_dynamics(model_, data_, cs_, scene_.gravity, phi, qd, tau_);
  if (&phi == &phi_) g_last_ = data_.G_ap.cwiseAbs().maxCoeff();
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
    if (g_act < kReturnFactor * g_home_) {
      set_partition(actuated_partition_);
      g_search_ = kSearchFactor * g_home_;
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
    g_search_ = kSearchFactor * std::max(g_best, g_home_);
  } else {
    g_search_ = 2.0 * g_now;  // nothing better here: look again when it is twice as bad
  }
}

template <int N>
void Simulator<N>::step() {
  stage_time_ = time();
  update_partition();
  if (steps_ % steps_per_control_ == 0) update_control();
  const JointVector<N> q_before = actuated(phi_);
  integrate_step<N>(
      scene_.solver.integrator, work_space_, phi_, qd_, scene_.solver.dt,
      [this](const PhiVector<N>& p, const JointVector<N>& v, PhiVector<N>& pd, JointVector<N>& a) {
        derivative(p, v, pd, a);
      },
      [this](const JointVector<N>& v, PhiVector<N>& pd) {
        dependent_rates(model_, data_, v);
        pd = data_.phid;
      });
  ++steps_;
  stage_time_ = time();
  if (!phi_.allFinite() || !qd_.allFinite()) fail("the state is not finite (the integration diverged)");
  if (scene_.solver.projection) {
    const ClosureResult res = project_to_closure(model_, data_, phi_);
    if (!res.converged) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "loop-closure projection failed (residual %.3g)", res.residual);
      fail(buf);
    }
    if (res.iterations > proj_iter_max_) proj_iter_max_ = res.iterations;
  }
  work_ += tau_.dot(actuated(phi_) - q_before);
}

template <int N>
void Simulator<N>::observe(Snapshot& s) {
  kinematics(model_, data_, cs_, phi_, qd_);
  s.t = time();
  s.q_a.resize(N);
  s.qd_a.resize(N);
  s.tau_a.resize(N);
  const JointVector<N> q = actuated(phi_);
  for (int i = 0; i < N; ++i) {
    s.q_a[i] = q[i];
    s.qd_a[i] = qd_[i];
    s.tau_a[i] = tau_[i];
  }
  fill_observables(model_, data_, scene_.gravity, s);
  s.work = work_;
}

}  // namespace loopsim
