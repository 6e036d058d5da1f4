// Shared test fixtures: the canonical scenes and random closed states.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "sim/step/simulator.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim::test {

inline std::string scene_path(const std::string& name) { return std::string(LOOPSIM_ASSETS) + "/scenes/" + name + ".json"; }
inline Scene scene(const std::string& name) { return load_scene(scene_path(name)); }
// Test-only scenes and mechanisms (tests/data/): variants of the reference
// mechanisms with the platform's centre of mass off its frame origin and full
// inertias, and fast-turning coasting scenes.
inline std::string data_path(const std::string& name) {
  return std::string(LOOPSIM_ASSETS) + "/../tests/data/" + name + ".json";
}

// A shell command's exit code and its stdout and stderr together.
struct ShellResult {
  int code = -1;
  std::string out;
};
inline ShellResult shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline const char* shoulder = "shoulder-track";
inline const char* stewart = "stewart-track";

// A closed configuration near home with random actuated offsets, reached by
// continuation so the assembly branch is kept; rejects near-singular ones.
template <int N>
PhiVector<N> random_closed_state(Simulator<N>& sim, std::mt19937& rng, double spread) {
  const Model<N>& m = sim.model();
  Data<N>& d = sim.data();
  std::uniform_real_distribution<double> u(-spread, spread);
  for (int r = 0; r < N; ++r) d.indep[r] = m.chains[r].actuated;
  for (int attempt = 0; attempt < 100; ++attempt) {
    PhiVector<N> phi = sim.phi();
    JointVector<N> dq;
    for (int r = 0; r < N; ++r) dq[r] = u(rng);
    bool ok = true;
    for (int s = 1; s <= 10 && ok; ++s) {
      for (int r = 0; r < N; ++r) phi[Model<N>::phi_index(r, m.chains[r].actuated)] += dq[r] / 10.0;
      ok = project_to_closure(m, d, phi).converged;
    }
    if (!ok) continue;
    open_chain_positions(m, d, phi);
    hocm_first_order(m, d);
    if (d.rcond_mech < 1e-4) continue;
    bool chains_ok = true;
    for (int r = 0; r < N; ++r) {
      d.luN.compute(d.J[r]);
      chains_ok = chains_ok && d.luN.rcond() > 1e-3;
    }
    if (chains_ok) return phi;
  }
  throw std::runtime_error("no random closed state found");
}

// The shoulder with chain 0's elbow straightened by continuation (the three
// elbows held as independent joints), the actuated joints independent again.
inline PhiVector<3> chain0_straight(Simulator<3>& sim) {
  const Model<3>& m = sim.model();
  Data<3>& d = sim.data();
  PhiVector<3> phi = sim.phi();
  d.indep = {1, 1, 1};
  const double elbow0 = phi[1];
  for (int s = 1; s <= 100; ++s) {
    phi[1] = elbow0 * (1.0 - s / 100.0);
    if (!project_to_closure(m, d, phi).converged) throw std::runtime_error("chain0_straight: no closure");
  }
  d.indep = {0, 0, 0};
  return phi;
}

template <int N>
JointVector<N> random_vector(std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  JointVector<N> v;
  for (int i = 0; i < N; ++i) v[i] = u(rng);
  return v;
}

}  // namespace loopsim::test
