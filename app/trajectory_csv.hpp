// The trajectory CSV of `loopsim simulate` (README.md, "Output formats"):
// t, q_a*, qd_a*, tau_a*, per body .x .y .z .vx .vy .vz .wx .wy .wz, platform
// .qw .qx .qy .qz, closure_pos, closure_vel, energy, then closure_rot, work;
// with the ODE world (--compare-ode) then the same body columns prefixed ode.,
// ode.closure_pos, ode.energy, dev_pos, dev_rot.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "sim/snapshot.hpp"

namespace loopsim {

class TrajectoryCsv {
 public:
  TrajectoryCsv(const std::string& path, int n_actuated, const std::vector<std::string>& body_names,
                bool with_ode = false);
  ~TrajectoryCsv();
  TrajectoryCsv(const TrajectoryCsv&) = delete;
  TrajectoryCsv& operator=(const TrajectoryCsv&) = delete;
  void write(const Snapshot& s, const Snapshot* ode = nullptr);  // ode: required with_ode
  void flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  int n_ = 0;
  size_t n_bodies_ = 0;
  bool with_ode_ = false;
};

}  // namespace loopsim
