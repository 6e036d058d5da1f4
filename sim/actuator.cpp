#include "sim/actuator.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "sim/error.hpp"

namespace loopsim {

double ActuatorLaw::reference(int i, double t) const {
  return offset[i] + amplitude[i] * std::sin(2.0 * M_PI * frequency * t + phase[i]);
}

double ActuatorLaw::effort(int i, double t, double q, double qd) const {
  switch (kind) {
    case Kind::None: return 0.0;
    case Kind::Pd: return kp * (reference(i, t) - q) - kd * qd;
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

void load_torque_csv(ActuatorLaw& law, const std::string& path, int n) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open torque history");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty torque history");
  // header: require t, tau_a0.. columns by position
  {
    std::stringstream hs(line);
    std::string name;
    std::vector<std::string> cols;
    while (std::getline(hs, name, ',')) cols.push_back(name);
    int tau_col = -1;
    for (size_t c = 0; c < cols.size(); ++c)
      if (cols[c] == "tau_a0") { tau_col = static_cast<int>(c); break; }
    if (cols.empty() || cols[0] != "t" || tau_col < 0)
      throw InputError(path + ": header must start with 't' and contain tau_a0..tau_a" + std::to_string(n - 1));
    law.csv_t.clear();
    law.csv_tau.clear();
    int lineno = 1;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.empty()) continue;
      std::stringstream ls(line);
      std::string cell;
      std::vector<double> vals;
      while (std::getline(ls, cell, ',')) {
        char* end = nullptr;
        const double v = std::strtod(cell.c_str(), &end);
        if (end == cell.c_str() || !std::isfinite(v))
          throw InputError(path + ":" + std::to_string(lineno) + ": not a finite number: '" + cell + "'");
        vals.push_back(v);
      }
      if (static_cast<int>(vals.size()) < tau_col + n)
        throw InputError(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(tau_col + n) + " columns");
      if (!law.csv_t.empty() && vals[0] <= law.csv_t.back())
        throw InputError(path + ":" + std::to_string(lineno) + ": time must increase");
      law.csv_t.push_back(vals[0]);
      law.csv_tau.emplace_back(vals.begin() + tau_col, vals.begin() + tau_col + n);
    }
  }
  if (law.csv_t.empty()) throw InputError(path + ": no rows in torque history");
}

}  // namespace loopsim
