#include "app/trajectory_csv.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sim/model/error.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/io/output_file.hpp"

namespace loopsim {

namespace {

void body_header(std::string& out, const std::string& prefix, const std::vector<std::string>& bodies) {
  for (size_t b = 0; b < bodies.size(); ++b) {
    for (const char* c : {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"}) out += "," + prefix + bodies[b] + "." + c;
    if (b == 0)
      for (const char* c : {"qw", "qx", "qy", "qz"}) out += "," + prefix + bodies[b] + "." + c;
  }
}

}  // namespace

TrajectoryCsv::TrajectoryCsv(const std::string& path, int n, const std::vector<std::string>& bodies, bool with_ode,
                             const std::string& flag)
    : path_(path), n_(n), n_bodies_(bodies.size()), with_ode_(with_ode) {
  fd_ = open_in_place(path, true, flag);
  buf_.reserve(2 * kBuffer);
  row_end_.reserve(1024);
  row_t_.reserve(1024);
  buf_ = "t";
  for (const char* p : {"q_a", "qd_a", "tau_a"})
    for (int i = 0; i < n; ++i) buf_ += "," + std::string(p) + std::to_string(i);
  body_header(buf_, "", bodies);
  buf_ += ",closure_pos,closure_vel,energy,closure_rot,work";
  if (with_ode_) {
    body_header(buf_, "ode.", bodies);
    buf_ += ",ode.closure_pos,ode.energy,dev_pos,dev_rot";
  }
  for (std::size_t a = 0, b; a <= buf_.size(); a = b + 1) {
    b = std::min(buf_.find(',', a), buf_.size());
    columns_.push_back(buf_.substr(a, b - a));
  }
  buf_ += '\n';
  // the header counts as "row 0": a failure in it names row 0
  row_end_.push_back(buf_.size());
  row_t_.push_back(0.0);
  rows_on_disk_ = -1;
}

TrajectoryCsv::~TrajectoryCsv() {
  try {
    close();
  } catch (...) {
  }
}

// %.17g, locale-independent (std::to_chars with a precision is printf's %g)
void TrajectoryCsv::cell(double v) {
  if (!std::isfinite(v) && bad_col_ < 0) bad_col_ = static_cast<long>(col_);
  ++col_;
  char s[40];
  const std::to_chars_result r = std::to_chars(s, s + sizeof s, v, std::chars_format::general, 17);
  buf_.append(s, r.ptr);
  buf_ += ',';
}

void TrajectoryCsv::end_row(double t) {
  buf_.back() = '\n';
  row_end_.push_back(buf_.size());
  row_t_.push_back(t);
  ++rows_;
  if (buf_.size() >= kBuffer) write_out();
}

void TrajectoryCsv::write(const Snapshot& s, const Snapshot* ode) {
  if (failed_) return;
  if (with_ode_ && !ode) throw InputError(path_ + ": a row without the ODE world's state");
  const std::size_t row_start = buf_.size();
  col_ = 0;
  bad_col_ = -1;
  auto body_row = [this](const Snapshot& x) {
    for (size_t b = 0; b < n_bodies_; ++b) {
      const BodyState& bs = x.bodies[b];
      for (int i = 0; i < 3; ++i) cell(bs.x[i]);
      for (int i = 0; i < 3; ++i) cell(bs.v[i]);
      for (int i = 0; i < 3; ++i) cell(bs.w[i]);
      if (b == 0) {
        cell(bs.q.w());
        cell(bs.q.x());
        cell(bs.q.y());
        cell(bs.q.z());
      }
    }
  };
  cell(s.t);
  for (const auto* v : {&s.q_a, &s.qd_a, &s.tau_a})
    for (int i = 0; i < n_; ++i) cell((*v)[i]);
  body_row(s);
  for (double v : {s.closure_pos, s.closure_vel, s.energy, s.closure_rot, s.work}) cell(v);
  if (with_ode_) {
    body_row(*ode);
    const Deviation d = platform_deviation(s, *ode);
    for (double v : {ode->closure_pos, ode->energy, d.pos, d.rot}) cell(v);
  }
  if (bad_col_ >= 0) {
    buf_.resize(row_start);
    char t[40];
    std::snprintf(t, sizeof t, "%.9g", s.t);
    throw SimulationError(path_ + ": t = " + t + " s: diverged: column '" + columns_[bad_col_] + "' is not finite");
  }
  end_row(s.t);
}

void TrajectoryCsv::write_out() {
  std::size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t w = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      failed_ = true;
      // the first row not completely on disk
      size_t k = 0;
      while (k < row_end_.size() && row_end_[k] <= done) ++k;
      const long row = rows_on_disk_ + 1 + static_cast<long>(k);
      char what[160];
      if (row <= 0)
        std::snprintf(what, sizeof what, ": write failed at row 0 (the header): %s", std::strerror(err));
      else
        std::snprintf(what, sizeof what, ": write failed at row %ld (t = %.9g s): %s", row,
                      k < row_t_.size() ? row_t_[k] : 0.0, std::strerror(err));
      buf_.clear();
      row_end_.clear();
      row_t_.clear();
      throw WriteError(path_ + what);
    }
    done += static_cast<std::size_t>(w);
  }
  rows_on_disk_ += static_cast<long>(row_end_.size());
  buf_.clear();
  row_end_.clear();
  row_t_.clear();
}

void TrajectoryCsv::flush() {
  if (failed_ || fd_ < 0 || buf_.empty()) return;
  write_out();
}

void TrajectoryCsv::close() {
  if (fd_ < 0) return;
  try {
    flush();
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0 && !failed_) {
    failed_ = true;
    throw WriteError(path_ + ": write failed at close (after row " + std::to_string(rows_on_disk_) +
                     "): " + std::strerror(errno));
  }
}

}  // namespace loopsim
