#include "sim/ode/ode_compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim/model/error.hpp"

namespace loopsim {

Deviation platform_deviation(const Snapshot& a, const Snapshot& b) {
  Deviation d;
  d.pos = (a.bodies[0].x - b.bodies[0].x).norm();
  d.rot = a.bodies[0].q.angularDistance(b.bodies[0].q);
  return d;
}

void ComparisonStats::record(const Snapshot& minimal, const Snapshot* ode) {
  closure_max = std::max(closure_max, minimal.closure_pos);
  if (!ode) return;
  ode_closure_max = std::max(ode_closure_max, ode->closure_pos);
  last = platform_deviation(minimal, *ode);
  largest.pos = std::max(largest.pos, last.pos);
  largest.rot = std::max(largest.rot, last.rot);
}

void check_ode_rows(const Scene& s, long every, const std::string& what) {
  const double dt_ode = ode_step(s, what);
  const long n_steps = std::lround(s.duration / s.solver.dt);
  for (const double interval : {static_cast<double>(every) * s.solver.dt, static_cast<double>(n_steps) * s.solver.dt}) {
    const double n = interval / dt_ode;
    if (std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
      throw InputError(what + ": the ODE time step " + std::to_string(dt_ode) +
                       " s must divide the output interval (--every x dt = " + std::to_string(every * s.solver.dt) +
                       " s) and the duration");
  }
}

OdeComparison::OdeComparison(Simulation& sim) : sim_(sim) {
  Snapshot start;
  sim_.observe(start);
  const Scene& s = sim_.scene();
  ode_ = std::make_unique<OdeWorld>(s, start);
  replay_ = s.ode.drive == OdeDrive::Replay;
  if (s.actuator.kind != ActuatorLaw::Kind::None) sim_steps_per_control_ = std::lround(s.actuator.period / s.solver.dt);
}

void OdeComparison::follow() {
  const double slack = 1e-6 * ode_->dt();
  while (ode_->time() < sim_.time() - slack) {
    const auto t0 = std::chrono::steady_clock::now();
    ode_->step();
    ode_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  // at a control instant the minimal model's effort is the one held from now on
  if (replay_ && sim_steps_per_control_ > 0 && sim_.steps() % sim_steps_per_control_ == 0) {
    sim_.observe(probe_);
    ode_->set_effort(probe_.tau_a);
  }
}

bool OdeComparison::aligned() const { return std::abs(ode_->time() - sim_.time()) < 1e-6 * ode_->dt(); }

}  // namespace loopsim
