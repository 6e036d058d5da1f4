// The solver's choices: the loop-constraint method, the integrator, what to do
// when a check fails, and the settings of a scene's "solver" section. Each
// enum has one name table; the scene reader, every --help text, the viewer's
// panel and the bench take the names from it. Adding an integrator: its
// enum value and row here, its step in step/integrators.hpp, its test.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>

namespace loopsim {

// How the loop constraints are evaluated (the paper's section 3).
enum class Method { Pcdm, Hocm, Ictm };
enum class Integrator { Euler, SymplecticEuler, Heun, Bs3, Rk4, Rk45 };
// What a failed check does: stop the run (exit 3), warn and go on, or nothing.
enum class Policy { Stop, Warn, Ignore };

template <class E>
struct NamedValue {
  E value;
  const char* name;
  const char* summary;  // one line for --help and the viewer's tooltips
};

inline constexpr NamedValue<Method> kMethods[] = {
    {Method::Ictm, "ictm", "intermediate coordinate transfer (3.3)"},
    {Method::Hocm, "hocm", "higher order loop constraints (3.2)"},
    {Method::Pcdm, "pcdm", "position constraint differentiation (3.1), by dual numbers"},
};
inline constexpr NamedValue<Integrator> kIntegrators[] = {
    {Integrator::Euler, "euler", "explicit Euler, order 1"},
    {Integrator::SymplecticEuler, "symplectic-euler", "semi-implicit Euler, order 1"},
    {Integrator::Heun, "heun", "Heun, order 2"},
    {Integrator::Bs3, "bs3", "Bogacki-Shampine, order 3"},
    {Integrator::Rk4, "rk4", "classical Runge-Kutta, order 4"},
    {Integrator::Rk45, "rk45", "Dormand-Prince 5(4), adaptive step to solver.tol"},
};
inline constexpr NamedValue<Policy> kPolicies[] = {
    {Policy::Stop, "stop", "stop the run (exit 3)"},
    {Policy::Warn, "warn", "warn and go on"},
    {Policy::Ignore, "ignore", "go on silently"},
};

template <class E, std::size_t K>
const char* name_of(const NamedValue<E> (&table)[K], E v) {
  for (const NamedValue<E>& row : table)
    if (row.value == v) return row.name;
  return "?";
}
template <class E, std::size_t K>
bool parse_name(const NamedValue<E> (&table)[K], const std::string& s, E& v) {
  for (const NamedValue<E>& row : table)
    if (s == row.name) {
      v = row.value;
      return true;
    }
  return false;
}
// "ictm, hocm, pcdm" (or with another separator: "ictm|hocm|pcdm")
template <class E, std::size_t K>
std::string name_list(const NamedValue<E> (&table)[K], const char* sep = ", ") {
  std::string out;
  for (const NamedValue<E>& row : table) out += (out.empty() ? "" : sep) + std::string(row.name);
  return out;
}

inline const char* method_name(Method m) { return name_of(kMethods, m); }
inline const char* integrator_name(Integrator i) { return name_of(kIntegrators, i); }
inline const char* policy_name(Policy p) { return name_of(kPolicies, p); }
inline bool parse_method(const std::string& s, Method& m) { return parse_name(kMethods, s, m); }
inline bool parse_integrator(const std::string& s, Integrator& i) { return parse_name(kIntegrators, s, i); }
inline bool parse_policy(const std::string& s, Policy& p) { return parse_name(kPolicies, s, p); }

struct SolverSettings {
  Method method = Method::Ictm;
  Integrator integrator = Integrator::Rk4;
  double dt = 1e-3;
  bool projection = true;
  bool adaptive_partition = true;  // independent joints may leave the actuated ones (algorithm/partition.hpp)
  // Search another partition when max|G_a^p| exceeds `partition_search` x its
  // value at the start (or at the last switch); return to the actuated joints
  // when theirs is below `partition_return` x the start value again. At 3 and
  // 1.5 fixed-step rk4 keeps its smooth-region accuracy through the switches
  // (docs/paper.md, independent coordinates).
  double partition_search = 3.0;
  double partition_return = 1.5;
  double ictm_rcond_min = 1e-6;
  double singular_rcond_min = 1e-10;
  double tol = 1e-9;                 // rk45: absolute error per step, positions (m, rad) and rates (m/s, rad/s)
  Policy on_defect = Policy::Stop;   // energy change of a step against its actuator work (step/simulator.hpp)
  double defect_max = 1e-2;          // a step's energy defect against the motion's energy (step/simulator.hpp)
  double balance_max = 0.0;          // the run's energy balance against it; 0: balance_limit's default
};

// The order of accuracy of a fixed-step integrator (rk45: its 5th order).
inline int integrator_order(Integrator i) {
  switch (i) {
    case Integrator::Euler: return 1;
    case Integrator::SymplecticEuler: return 1;
    case Integrator::Heun: return 2;
    case Integrator::Bs3: return 3;
    case Integrator::Rk4: return 4;
    case Integrator::Rk45: return 5;
  }
  return 1;
}

// The largest energy balance error a run may reach, relative to the motion's
// energy (step/simulator.hpp): solver.balance_max where set, else by the
// integrator's order p, about 100 times the worst of the six reference scenes
// at dt = 1 ms and above the hard test scenes (docs/accuracy.md); rk45
// 1e3 tol / L (tol in m, L the mechanism's length), within [1e-9, 5e-2].
inline double balance_limit(const SolverSettings& s, double length) {
  if (s.balance_max > 0.0) return s.balance_max;
  if (s.integrator == Integrator::Rk45) return std::clamp(1e3 * s.tol / length, 1e-9, 5e-2);
  const int p = integrator_order(s.integrator);
  return p == 1 ? 5e-2 : p == 2 ? 2e-3 : p == 3 ? 1e-3 : 1e-4;
}

}  // namespace loopsim
