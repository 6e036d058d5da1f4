// Assembly: every chain's joints for a platform pose, before the first step.
//
// The paper starts from a closed configuration; a mechanism file gives only
// the platform's home pose and, optionally, a Newton start ("seed") per
// joint. assemble_chain solves chain r's inverse kinematics (solve_chain_ik)
// from the file's seeds first, so a file whose seeds converge keeps exactly
// that solution; then from the mirrored seeds (the other branch of each
// elbow), and from a fixed set of starts spread over the joints' ranges. It
// takes the first solution with every joint inside its range (a revolute
// angle may be shifted by whole turns into it; one without a range is given
// its angle in (-pi, pi]). It also measures whether the pose is within the
// chain's reach at all (the triangle inequality on its link offsets and
// slider strokes), so that a refusal can say which of the two failed.
#pragma once

#include <cmath>
#include <limits>
#include <random>

#include "sim/algorithm/loop_closure.hpp"

namespace loopsim {

struct ChainAssembly {
  bool found = false;
  int starts = 0;                                             // starts tried
  double closest = std::numeric_limits<double>::infinity();  // best residual of a start that failed (units of L)
  // a converged solution outside the ranges (when no solution inside exists)
  bool out_of_range = false;
  int joint = -1;
  double value = 0.0;
  // the pose's distance from the chain's first joint and the chain's reach (m)
  double needs = 0.0, reach = std::numeric_limits<double>::infinity();
};

// The largest distance chain c can put between its first joint and its last
// link's origin: its link offsets plus its sliders' strokes (infinite for a
// slider without a range).
template <int N>
double chain_reach(const ChainModel<N>& c, const ChainDesc& cd) {
  double reach = 0.0;
  for (int j = 0; j < N; ++j) {
    if (j > 0) reach += c.joints[j].t0.norm();
    if (c.joints[j].type == JointType::Prismatic)
      reach += std::max(std::abs(cd.joints[j].lower), std::abs(cd.joints[j].upper));
  }
  return reach;
}

namespace detail {
// q with every revolute angle shifted by whole turns into its range where
// that is possible; the first joint outside its range, or -1.
template <int N>
int fit_ranges(const ChainModel<N>& c, const ChainDesc& cd, Eigen::Matrix<double, N, 1>& q) {
  int bad = -1;
  for (int j = 0; j < N; ++j) {
    const JointDesc& jd = cd.joints[j];
    if (c.joints[j].type == JointType::Revolute && (q[j] < jd.lower || q[j] > jd.upper) &&
        std::isfinite(jd.lower)) {
      const double turns = std::ceil((jd.lower - q[j]) / (2.0 * M_PI));
      if (std::isfinite(turns) && std::abs(turns) < 1e6) q[j] += turns * 2.0 * M_PI;
    }
    if ((q[j] < jd.lower || q[j] > jd.upper) && bad < 0) bad = j;
  }
  return bad;
}
// Another start than the seeds may land whole turns away: a revolute joint
// without a range (the file's default, +-1e300) is given its angle in (-pi, pi].
template <int N>
void wrap_free_angles(const ChainModel<N>& c, const ChainDesc& cd, Eigen::Matrix<double, N, 1>& q) {
  for (int j = 0; j < N; ++j)
    if (c.joints[j].type == JointType::Revolute && cd.joints[j].lower <= -1e299 && cd.joints[j].upper >= 1e299)
      q[j] = std::remainder(q[j], 2.0 * M_PI);
}
}  // namespace detail

template <int N>
ChainAssembly assemble_chain(const Model<N>& model, const ChainDesc& cd, int r, const Pose& X,
                             Eigen::Matrix<double, N, 1>& q_out, int n_spread = 24) {
  using Q = Eigen::Matrix<double, N, 1>;
  const ChainModel<N>& c = model.chains[r];
  ChainAssembly out;
  Q seed;
  for (int j = 0; j < N; ++j) seed[j] = cd.joints[j].seed;
  std::mt19937 rng(1234u + static_cast<unsigned>(r));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto start = [&](int k) {
    if (k == 0) return seed;
    if (k == 1) return Q(-seed);
    Q q;
    for (int j = 0; j < N; ++j) {
      const JointDesc& jd = cd.joints[j];
      const bool bounded = std::isfinite(jd.lower) && std::isfinite(jd.upper) && jd.upper - jd.lower < 1e6;
      if (bounded) q[j] = jd.lower + (jd.upper - jd.lower) * u(rng);
      else if (c.joints[j].type == JointType::Revolute) q[j] = -M_PI + 2.0 * M_PI * u(rng);
      else q[j] = seed[j] + model.length * (u(rng) - 0.5);
    }
    return q;
  };
  {  // is the pose within the chain's reach at all?
    const Eigen::Vector3d base = c.joints[0].t0, end = X.p + X.R * c.attach_P;
    Eigen::Vector3d gap = end - base;
    if constexpr (N == 3) gap.z() = 0.0;  // planar: the plane's coordinates only
    out.needs = gap.norm();
    out.reach = chain_reach(c, cd);
  }
  for (int k = 0; k < 2 + n_spread; ++k) {
    Q q = start(k);
    if (k == 1 && seed.isZero()) continue;  // the same start again
    ++out.starts;
    const ClosureResult res = solve_chain_ik(model, r, X, q);
    if (!res.converged) {
      if (res.residual < out.closest) out.closest = res.residual;
      continue;
    }
    if (k > 0) detail::wrap_free_angles(c, cd, q);
    const int bad = detail::fit_ranges(c, cd, q);  // changes only joints outside their ranges
    if (bad < 0) {
      q_out = q;
      out.found = true;
      return out;
    }
    if (!out.out_of_range) {
      out.out_of_range = true;
      out.joint = bad;
      out.value = q[bad];
      q_out = q;
    }
  }
  return out;
}

}  // namespace loopsim
