#include "app/cli.hpp"

#include <cmath>
#include <cstdlib>

#include "sim/error.hpp"

namespace loopsim::cli {

const char* kVersion = "0.1.0";

Args::Args(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") help_ = true;
    else args_.push_back(a);
  }
  used_.assign(args_.size(), false);
}

bool Args::flag(const std::string& name) {
  for (size_t i = 0; i < args_.size(); ++i)
    if (!used_[i] && args_[i] == name) { used_[i] = true; return true; }
  return false;
}

bool Args::value(const std::string& name, std::string& out) {
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i] == name) {
      if (i + 1 >= args_.size()) throw InputError(name + ": missing value");
      used_[i] = used_[i + 1] = true;
      out = args_[i + 1];
      return true;
    }
    if (args_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      out = args_[i].substr(name.size() + 1);
      return true;
    }
  }
  return false;
}

std::vector<std::string> Args::positional() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i].size() > 1 && args_[i][0] == '-') throw InputError(args_[i] + ": unknown option (see --help)");
    out.push_back(args_[i]);
  }
  return out;
}

double parse_double(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x)) throw InputError(flag + ": not a number: '" + v + "'");
  return x;
}

long parse_long(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') throw InputError(flag + ": not an integer: '" + v + "'");
  return x;
}

bool parse_on_off(const std::string& flag, const std::string& v) {
  if (v == "on") return true;
  if (v == "off") return false;
  throw InputError(flag + ": expected on or off, got '" + v + "'");
}

SolverFlags read_solver_flags(Args& a) {
  SolverFlags f;
  a.value("--method", f.method);
  a.value("--integrator", f.integrator);
  a.value("--dt", f.dt);
  a.value("--duration", f.duration);
  a.value("--projection", f.projection);
  a.value("--independent", f.independent);
  return f;
}

void apply_solver_flags(const SolverFlags& f, Scene& s) {
  if (!f.method.empty() && !parse_method(f.method, s.solver.method))
    throw InputError("--method: unknown method '" + f.method + "' (ictm, hocm, pcdm)");
  if (!f.integrator.empty() && !parse_integrator(f.integrator, s.solver.integrator))
    throw InputError("--integrator: unknown integrator '" + f.integrator + "' (euler, symplectic-euler, rk4)");
  if (!f.dt.empty()) {
    s.solver.dt = parse_double("--dt", f.dt);
    check_step(s, "--dt");
  }
  if (!f.duration.empty()) {
    s.duration = parse_double("--duration", f.duration);
    if (!(s.duration > 0)) throw InputError("--duration: must be positive, got '" + f.duration + "'");
  }
  if (!f.projection.empty()) s.solver.projection = parse_on_off("--projection", f.projection);
  if (!f.independent.empty()) {
    if (f.independent != "adaptive" && f.independent != "actuated")
      throw InputError("--independent: expected adaptive or actuated, got '" + f.independent + "'");
    s.solver.adaptive_partition = f.independent == "adaptive";
  }
}

OdeCliFlags read_ode_flags(Args& a) {
  OdeCliFlags f;
  f.compare = a.flag("--compare-ode");
  a.value("--ode-stepper", f.values.stepper);
  a.value("--ode-iterations", f.values.iterations);
  a.value("--ode-erp", f.values.erp);
  a.value("--ode-cfm", f.values.cfm);
  a.value("--ode-dt", f.values.dt);
  a.value("--ode-drive", f.values.drive);
  return f;
}

void apply_ode_flags(const OdeCliFlags& f, Scene& s) {
  const OdeFlags& v = f.values;
  const bool any = !(v.stepper + v.iterations + v.erp + v.cfm + v.dt + v.drive).empty();
  if (any && !f.compare) throw InputError("--ode-*: the ODE options need --compare-ode");
  loopsim::apply_ode_flags(v, s.ode);
}

const char* kOdeHelp =
    "ODE comparison (defaults from the scene's \"ode\" section):\n"
    "  --compare-ode                    run the same mechanism in the Open Dynamics Engine\n"
    "                                   alongside\n"
    "  --ode-drive law|replay           the actuator law on the ODE world's own state, or\n"
    "                                   the minimal model's efforts (open loop)\n"
    "  --ode-stepper world|quick        dWorldStep or dWorldQuickStep\n"
    "  --ode-iterations N               dWorldQuickStep iterations (default 20)\n"
    "  --ode-erp X --ode-cfm X          error reduction / constraint force mixing\n"
    "  --ode-dt SECONDS                 ODE step (default: --dt)\n";

}  // namespace loopsim::cli
