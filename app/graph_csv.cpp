#include "app/graph_csv.hpp"

#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "sim/io/output_file.hpp"
#include "sim/model/error.hpp"

namespace loopsim {

GraphCsv::GraphCsv(const std::string& path, const GraphMechanism& g, const std::vector<int>& efforts, bool ode)
    : path_(path), fd_(open_in_place(path, true, "--out")), efforts_(efforts) {
  text_ = "t";
  for (const GraphJoint& j : g.joints) text_ += "," + j.name;
  for (const GraphJoint& j : g.joints) text_ += "," + j.name + ".rate";
  for (int j : efforts_) text_ += "," + g.joints[j].name + ".effort";
  text_ += ",energy,work,closure";
  if (ode) {
    for (const GraphJoint& j : g.joints) text_ += ",ode." + j.name;
    text_ += ",ode.closure,dev_q";
  }
  text_ += "\n";
}

GraphCsv::~GraphCsv() {
  if (fd_ >= 0) ::close(fd_);
}

void GraphCsv::row(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& tau, double e,
                   double w, double closure, const Eigen::VectorXd* ode_q, double ode_closure) {
  char buf[40];
  row_.clear();
  auto cell = [&](double v) {
    if (!std::isfinite(v)) throw SimulationError("diverged: a non-finite value at t = " + std::to_string(t) + " s");
    std::snprintf(buf, sizeof buf, ",%.17g", v);
    row_ += buf;
  };
  std::snprintf(buf, sizeof buf, "%.17g", t);
  row_ += buf;
  for (double v : q) cell(v);
  for (double v : qd) cell(v);
  for (int j : efforts_) cell(tau[j]);
  cell(e);
  cell(w);
  cell(closure);
  if (ode_q) {
    for (double v : *ode_q) cell(v);
    cell(ode_closure);
    cell((q - *ode_q).cwiseAbs().maxCoeff());
  }
  text_ += row_;
  text_ += "\n";
  if (text_.size() > (64u << 10)) flush();
}

void GraphCsv::flush() {
  write_all(fd_, text_.data(), text_.size(), path_);
  text_.clear();
}

void GraphCsv::close() {
  flush();
  close_checked(fd_, path_);
  fd_ = -1;
}

}  // namespace loopsim
