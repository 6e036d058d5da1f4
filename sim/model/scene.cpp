#include "sim/model/scene.hpp"

#include <cmath>
#include <cstdio>

#include "sim/model/error.hpp"

namespace loopsim {

void check_step(const Scene& s, const std::string& what) {
  const double dt = s.solver.dt;
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError(what + ": time step must be positive, got " + std::to_string(dt));
  char buf[160];
  if (!(dt <= s.duration)) {
    std::snprintf(buf, sizeof buf, ": time step %g s is longer than the duration %g s", dt, s.duration);
    throw InputError(what + buf);
  }
  if (!(s.duration / dt <= kMaxSteps)) {
    std::snprintf(buf, sizeof buf, ": time step %g s makes %.3g steps over the duration %g s (at most %g)", dt,
                  s.duration / dt, s.duration, kMaxSteps);
    throw InputError(what + buf);
  }
  if (s.actuator.kind == ActuatorLaw::Kind::None) return;
  const double n = s.actuator.period / dt;
  if (std::abs(n - std::round(n)) > 1e-9 * n || std::round(n) < 1)
    throw InputError(what + ": time step " + std::to_string(dt) + " s must divide the control period " +
                     std::to_string(s.actuator.period) + " s");
}

}  // namespace loopsim
