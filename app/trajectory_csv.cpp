#include "app/trajectory_csv.hpp"

#include <cerrno>
#include <cstring>

#include "sim/error.hpp"
#include "sim/ode_compare.hpp"

namespace loopsim {

namespace {

void body_header(std::FILE* f, const std::string& prefix, const std::vector<std::string>& bodies) {
  for (size_t b = 0; b < bodies.size(); ++b) {
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"})
      std::fprintf(f, ",%s%s.%s", prefix.c_str(), bodies[b].c_str(), c);
    if (b == 0)
      for (const char* c : {"qw", "qx", "qy", "qz"}) std::fprintf(f, ",%s%s.%s", prefix.c_str(), bodies[b].c_str(), c);
  }
}

void body_row(std::FILE* f, const Snapshot& s, size_t n_bodies) {
  for (size_t b = 0; b < n_bodies; ++b) {
    const BodyState& bs = s.bodies[b];
    std::fprintf(f, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", bs.x.x(), bs.x.y(), bs.x.z(), bs.v.x(),
                 bs.v.y(), bs.v.z(), bs.w.x(), bs.w.y(), bs.w.z());
    if (b == 0) std::fprintf(f, ",%.17g,%.17g,%.17g,%.17g", bs.q.w(), bs.q.x(), bs.q.y(), bs.q.z());
  }
}

}  // namespace

TrajectoryCsv::TrajectoryCsv(const std::string& path, int n, const std::vector<std::string>& bodies, bool with_ode)
    : path_(path), n_(n), n_bodies_(bodies.size()), with_ode_(with_ode) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw InputError(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(f_, "t");
  for (const char* p : {"q_a", "qd_a", "tau_a"})
    for (int i = 0; i < n; ++i) std::fprintf(f_, ",%s%d", p, i);
  body_header(f_, "", bodies);
  std::fprintf(f_, ",closure_pos,closure_vel,energy,closure_rot,work");
  if (with_ode_) {
    body_header(f_, "ode.", bodies);
    std::fprintf(f_, ",ode.closure_pos,ode.energy,dev_pos,dev_rot");
  }
  std::fprintf(f_, "\n");
}

TrajectoryCsv::~TrajectoryCsv() {
  if (f_) std::fclose(f_);
}

void TrajectoryCsv::write(const Snapshot& s, const Snapshot* ode) {
  std::fprintf(f_, "%.17g", s.t);
  for (const auto* v : {&s.q_a, &s.qd_a, &s.tau_a})
    for (int i = 0; i < n_; ++i) std::fprintf(f_, ",%.17g", (*v)[i]);
  body_row(f_, s, n_bodies_);
  std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g", s.closure_pos, s.closure_vel, s.energy, s.closure_rot, s.work);
  if (with_ode_) {
    if (!ode) throw InputError(path_ + ": a row without the ODE world's state");
    body_row(f_, *ode, n_bodies_);
    const Deviation d = platform_deviation(s, *ode);
    std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g", ode->closure_pos, ode->energy, d.pos, d.rot);
  }
  std::fprintf(f_, "\n");
}

void TrajectoryCsv::flush() { std::fflush(f_); }

}  // namespace loopsim
