#include "sim/model/actuator.hpp"

#include <cmath>
#include <cstdlib>

#include "sim/model/error.hpp"

namespace loopsim {

double ActuatorLaw::reference(int i, double t) const {
  return offset[i] + amplitude[i] * std::sin(2.0 * M_PI * frequency * t + phase[i]);
}

double ActuatorLaw::effort(int i, double t, double q, double qd) const {
  switch (kind) {
    case Kind::None: return 0.0;
    case Kind::Pd: return kp * (reference(i, t) - q) - kd * qd;
    case Kind::Constant: return constant[i];
    case Kind::Csv: {
      // last row with csv_t <= t (binary search; small tolerance for round-off in t_k)
      size_t lo = 0, hi = csv_t.size();
      while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (csv_t[mid] <= t + 1e-12) lo = mid; else hi = mid;
      }
      return csv_tau[lo][i];
    }
  }
  return 0.0;
}

}  // namespace loopsim
