// Simulator<N>'s start state (simulator.hpp): the home pose from each chain's
// inverse kinematics (algorithm/assembly.hpp), the scene's initial pose, actuated positions and rates,
// every joint in its range, and the scales the checks and the partition rule
// measure against (the start energy, the weight, the home rate-map size).
// Included at the end of simulator.hpp.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>

#include "sim/step/simulator.hpp"

namespace loopsim {

template <int N>
void Simulator<N>::assemble() {
  // Home pose: each chain's inverse kinematics from the mechanism file's seed.
  const MechanismDesc& md = scene_.mechanism;
  // Every joint within its range ("range" or "branch") at assembly.
  auto check_ranges = [&](const std::string& what) {
    for (int r = 0; r < N; ++r)
      for (int j = 0; j < N; ++j) {
        const JointDesc& jd = md.chains[r].joints[j];
        const double q = phi_[Model<N>::phi_index(r, j)];
        if (q < jd.lower || q > jd.upper)
          throw InputError(what + ": joint '" + md.chains[r].name + "." + jd.name + "' would be at " +
                           std::to_string(q) + ", outside its range [" + std::to_string(jd.lower) + ", " +
                           std::to_string(jd.upper) + "]");
      }
  };
  auto solve_pose = [&](const Pose& X, const std::string& field) {
    for (int r = 0; r < N; ++r) {
      JointVector<N> q;
      const ChainDesc& cd = md.chains[r];
      const ChainAssembly a = assemble_chain(model_, cd, r, X, q);
      char buf[192];
      if (!a.found && a.needs > a.reach * (1.0 + 1e-9)) {
        std::snprintf(buf, sizeof buf, "' cannot reach the platform pose (needs %.3g m from its first joint, has at most %.3g m)",
                      a.needs, a.reach);
        throw InputError(field + ": unreachable: chain '" + cd.name + buf);
      }
      if (!a.found && a.out_of_range) {
        std::snprintf(buf, sizeof buf, "' reaches the platform pose only with joint '%s' at %.6g, outside its range [%.6g, %.6g]",
                      cd.joints[a.joint].name.c_str(), a.value, cd.joints[a.joint].lower, cd.joints[a.joint].upper);
        throw InputError(field + ": no assembly within the joint ranges: chain '" + cd.name + buf);
      }
      if (!a.found) {
        std::snprintf(buf, sizeof buf, "' from its seeds and %d other starts; closest residual %.3g of the mechanism's length %.3g m",
                      a.starts - 1, a.closest, model_.length);
        throw InputError(field + ": no assembly found for chain '" + cd.name + buf + " (try other 'seed' values)");
      }
      for (int j = 0; j < N; ++j) phi_[Model<N>::phi_index(r, j)] = q[j];
    }
    check_ranges(field + ": unreachable");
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
  if (!scene_.initial.actuated_positions.empty()) check_ranges(scene_.file + ": field 'initial.actuated_positions'");
  qd_ = Eigen::Map<const JointVector<N>>(scene_.initial.actuated_velocities.data());
  if (!qd_.allFinite() || qd_.cwiseAbs().maxCoeff() > kMaxRate)
    throw InputError(scene_.file + ": field 'initial.actuated_velocities': each rate must be finite and at most 1e6");
  kinematics(model_, data_, cs_, phi_, qd_);
  Snapshot start;
  fill_observables(model_, data_, scene_.gravity, start);
  if (const char* what = non_finite_field(start)) {
    throw InputError(scene_.file + ": the start state is not finite (" + what +
                     "): 'gravity', a mass or a length of '" + md.file + "' is too large");
  }
  double mass = model_.platform.mass;
  for (const auto& c : model_.chains)
    for (int bi = 0; bi < c.n_bodies; ++bi) mass += c.bodies[bi].mass;
  force_g_ = mass * scene_.gravity.norm();
  e0_ = start.energy;
  // The partition rule's scores are pure numbers (partition.hpp); a score of
  // 1 (a dependent rate per independent rate) is the least that counts as home.
  g_home_ = std::max(1.0, rate_map_size(model_, data_));
  g_last_ = rate_map_size(model_, data_);
  g_search_ = scene_.solver.partition_search * g_home_;
  if (!(data_.rcond_mech >= cs_.singular_rcond_min)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "the initial configuration is singular (reciprocal condition %.3g)", data_.rcond_mech);
    throw InputError(scene_.file + ": field 'initial': " + buf);
  }
}

}  // namespace loopsim
