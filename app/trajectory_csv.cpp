#include "app/trajectory_csv.hpp"

#include <cerrno>
#include <cstring>

#include "sim/error.hpp"

namespace loopsim {

TrajectoryCsv::TrajectoryCsv(const std::string& path, int n, const std::vector<std::string>& bodies)
    : path_(path), n_(n), n_bodies_(bodies.size()) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw InputError(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(f_, "t");
  for (const char* p : {"q_a", "qd_a", "tau_a"})
    for (int i = 0; i < n; ++i) std::fprintf(f_, ",%s%d", p, i);
  for (size_t b = 0; b < bodies.size(); ++b) {
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"}) std::fprintf(f_, ",%s.%s", bodies[b].c_str(), c);
    if (b == 0)
      for (const char* c : {"qw", "qx", "qy", "qz"}) std::fprintf(f_, ",%s.%s", bodies[b].c_str(), c);
  }
  std::fprintf(f_, ",closure_pos,closure_vel,energy,closure_rot,work\n");
}

TrajectoryCsv::~TrajectoryCsv() {
  if (f_) std::fclose(f_);
}

void TrajectoryCsv::write(const Snapshot& s) {
  std::fprintf(f_, "%.17g", s.t);
  for (const auto* v : {&s.q_a, &s.qd_a, &s.tau_a})
    for (int i = 0; i < n_; ++i) std::fprintf(f_, ",%.17g", (*v)[i]);
  for (size_t b = 0; b < n_bodies_; ++b) {
    const BodyState& bs = s.bodies[b];
    std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", bs.x.x(), bs.x.y(), bs.x.z(), bs.v.x(),
                 bs.v.y(), bs.v.z(), bs.w.x(), bs.w.y(), bs.w.z());
    if (b == 0) std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g", bs.q.w(), bs.q.x(), bs.q.y(), bs.q.z());
  }
  std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g\n", s.closure_pos, s.closure_vel, s.energy, s.closure_rot, s.work);
}

void TrajectoryCsv::flush() { std::fflush(f_); }

}  // namespace loopsim
