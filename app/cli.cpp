// The command-line parser. It stays hand-written (mended, not replaced by
// Debian's CLI11, libcli11-dev): it is small, every command already reads its
// flags through Args, and what CLI11 would add here (empty and repeated
// values, unknown options, number ranges) takes a few lines.
#include "app/cli.hpp"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "sim/model/error.hpp"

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
  bool found = false;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i] || args_[i] != name) continue;
    if (found) throw InputError(name + ": given twice");
    used_[i] = found = true;
  }
  return found;
}

// --name VALUE or --name=VALUE, once; the value must not be empty.
bool Args::value(const std::string& name, std::string& out) {
  bool found = false;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    const bool split = args_[i] == name, joined = args_[i].rfind(name + "=", 0) == 0;
    if (!split && !joined) continue;
    if (found) throw InputError(name + ": given twice");
    found = true;
    used_[i] = true;
    if (split) {
      if (i + 1 >= args_.size()) throw InputError(name + ": missing value");
      used_[++i] = true;
      out = args_[i];
    } else {
      out = args_[i].substr(name.size() + 1);
    }
    if (out.empty()) throw InputError(name + ": empty value");
  }
  return found;
}

std::vector<std::string> Args::positional() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i].size() > 1 && args_[i][0] == '-') throw InputError(args_[i] + ": unknown option (see --help)");
    if (args_[i].empty()) throw InputError("empty argument");
    out.push_back(args_[i]);
  }
  return out;
}

// Finite and not subnormal: 1e400, nan, inf, 1e-310 are refused.
double parse_double(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x)) throw InputError(flag + ": not a number: '" + v + "'");
  if (errno == ERANGE || std::fpclassify(x) == FP_SUBNORMAL)
    throw InputError(flag + ": out of the range of a double: '" + v + "'");
  return x;
}

// A whole number that fits an int.
long parse_long(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') throw InputError(flag + ": not an integer: '" + v + "'");
  if (errno == ERANGE || x > INT_MAX || x < -INT_MAX) throw InputError(flag + ": out of range: '" + v + "'");
  return x;
}

void parse_size(const std::string& v, int& w, int& h) {
  const size_t x = v.find_first_of("xX");
  auto side = [&](const std::string& s) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InputError("--size: expected WxH, e.g. 1280x720, got '" + v + "'");
    return std::stoi(s);
  };
  if (x == std::string::npos) throw InputError("--size: expected WxH, e.g. 1280x720, got '" + v + "'");
  w = side(v.substr(0, x));
  h = side(v.substr(x + 1));
  if (w < 16 || h < 16 || w > 8192 || h > 8192) throw InputError("--size: width and height must lie in 16..8192, got '" + v + "'");
}

void parse_camera(const std::string& v, CameraSettings& c) {
  std::vector<std::string> f;
  for (size_t a = 0;;) {
    const size_t b = v.find(',', a);
    f.push_back(v.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  if (f.size() != 3 && f.size() != 6)
    throw InputError("--camera: expected AZ,EL,DIST or AZ,EL,DIST,TX,TY,TZ (degrees, degrees, metres; the target in "
                     "metres), got '" + v + "'");
  const double az = parse_double("--camera", f[0]), el = parse_double("--camera", f[1]), d = parse_double("--camera", f[2]);
  if (const char* why = camera_azimuth_problem(az)) throw InputError(std::string("--camera: azimuth ") + why);
  if (const char* why = camera_elevation_problem(el)) throw InputError(std::string("--camera: elevation ") + why);
  if (const char* why = camera_distance_problem(d)) throw InputError(std::string("--camera: distance ") + why);
  c.azimuth_deg = az;
  c.elevation_deg = el;
  c.distance = d;
  if (f.size() == 6) {
    Eigen::Vector3d t;
    for (int i = 0; i < 3; ++i) t[i] = parse_double("--camera", f[3 + i]);
    if (const char* why = camera_target_problem(t)) throw InputError(std::string("--camera: target ") + why);
    c.target = t;
  }
}

void apply_camera_flag(const CameraSettings& flag, CameraSettings& c) {
  c.azimuth_deg = flag.azimuth_deg;
  c.elevation_deg = flag.elevation_deg;
  c.distance = flag.distance;
  if (flag.target) c.target = flag.target;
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
  a.value("--tol", f.tol);
  a.value("--on-defect", f.on_defect);
  return f;
}

void apply_solver_flags(const SolverFlags& f, Scene& s) {
  if (!f.method.empty() && !parse_method(f.method, s.solver.method))
    throw InputError("--method: unknown method '" + f.method + "' (" + name_list(kMethods) + ")");
  if (!f.integrator.empty() && !parse_integrator(f.integrator, s.solver.integrator))
    throw InputError("--integrator: unknown integrator '" + f.integrator + "' (" + name_list(kIntegrators) + ")");
  if (!f.dt.empty()) s.solver.dt = parse_double("--dt", f.dt);
  if (!f.duration.empty()) {
    s.duration = parse_double("--duration", f.duration);
    if (!(s.duration > 0 && s.duration <= kMaxDuration))
      throw InputError("--duration: must be positive and at most 1e6 s, got '" + f.duration + "'");
  }
  if (!f.dt.empty() || !f.duration.empty()) check_step(s, f.dt.empty() ? "--duration" : "--dt");
  if (!f.projection.empty()) s.solver.projection = parse_on_off("--projection", f.projection);
  if (!f.independent.empty()) {
    if (f.independent != "adaptive" && f.independent != "actuated")
      throw InputError("--independent: expected adaptive or actuated, got '" + f.independent + "'");
    s.solver.adaptive_partition = f.independent == "adaptive";
  }
  if (!f.tol.empty()) {
    s.solver.tol = parse_double("--tol", f.tol);
    if (!(s.solver.tol >= 1e-14 && s.solver.tol <= 1.0)) throw InputError("--tol: must be in [1e-14, 1], got '" + f.tol + "'");
  }
  if (!f.on_defect.empty() && !parse_policy(f.on_defect, s.solver.on_defect))
    throw InputError("--on-defect: expected " + name_list(kPolicies) + ", got '" + f.on_defect + "'");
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
  const double dt = s.ode.dt > 0.0 ? s.ode.dt : s.solver.dt;
  if (f.compare && !(s.duration / dt <= kMaxSteps)) {
    char buf[128];
    std::snprintf(buf, sizeof buf, ": ODE time step %g s makes %.3g steps over the duration %g s (at most %g)", dt,
                  s.duration / dt, s.duration, kMaxSteps);
    throw InputError((v.dt.empty() ? s.file + ": field 'ode.dt'" : std::string("--ode-dt")) + buf);
  }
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

std::string one_line(const std::string& msg) {
  constexpr size_t kMax = 2000;
  std::string out;
  size_t n = 0;
  for (; n < msg.size() && out.size() < kMax; ++n) {
    const unsigned char c = static_cast<unsigned char>(msg[n]);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  while (n < msg.size() && (static_cast<unsigned char>(msg[n]) & 0xc0) == 0x80) out += msg[n++];  // whole UTF-8 character
  if (n < msg.size()) out += "... (" + std::to_string(msg.size() - n) + " more characters)";
  return out;
}


PackIsa simd_from_environment() {
  static const PackIsa isa = [] {
    const char* env = std::getenv("LOOPSIM_SIMD");
    PackIsa out = widest_pack_isa();
    if (env && *env && !parse_pack_isa(env, out))
      throw InputError(std::string("environment variable LOOPSIM_SIMD: expected off, avx2 or avx512, got '") + env + "'");
    return out;
  }();
  return isa;
}

void refuse_chain_solver_flags(const SolverFlags& f) {
  struct OnlyChains {
    const char* flag;
    const std::string* value;
    const char* why;
  };
  const OnlyChains only_chains[] = {
      {"--method", &f.method,
       "the general path evaluates every loop by its cut's position constraints differentiated in closed form (pcdm); "
       "ictm and hocm need the N chains of a fully parallel mechanism"},
      {"--projection", &f.projection, "the general path always projects onto the loop closure"},
      {"--on-defect", &f.on_defect, "the general path reports the energy balance in its summary line, with no per-step check"}};
  for (const OnlyChains& o : only_chains)
    if (!o.value->empty()) throw InputError(std::string(o.flag) + ": " + o.why);
  if (!f.integrator.empty() && f.integrator != "rk4" && f.integrator != "rk45")
    throw InputError("--integrator: '" + f.integrator + "': a graph mechanism steps with rk4 or rk45");
  if (!f.independent.empty() && f.independent != "adaptive" && f.independent != "actuated")
    throw InputError("--independent: expected adaptive or actuated, got '" + f.independent + "'");
}

void refuse_graph_ode_flags(const OdeCliFlags& f, const std::string& command) {
  const OdeFlags& o = f.values;
  const std::string why = ": " + command + " draws no ODE ghost for a graph scene (simulate --compare-ode compares it)";
  if (f.compare) throw InputError("--compare-ode" + why);
  const std::pair<const char*, const std::string*> ode[] = {
      {"--ode-stepper", &o.stepper}, {"--ode-iterations", &o.iterations}, {"--ode-erp", &o.erp},
      {"--ode-cfm", &o.cfm},         {"--ode-dt", &o.dt},                 {"--ode-drive", &o.drive}};
  for (const auto& [flag, value] : ode)
    if (!value->empty()) throw InputError(std::string(flag) + why);
}

void apply_graph_solver_flags(const SolverFlags& f, GraphScene& s) {
  if (!f.dt.empty()) s.dt = parse_double("--dt", f.dt);
  if (!f.duration.empty()) s.duration = parse_double("--duration", f.duration);
  if (!(s.dt > 0 && s.dt <= 0.1)) throw InputError("--dt: must lie in (0, 0.1] s");
  if (!(s.duration > 0 && s.duration / s.dt <= 1e9)) throw InputError("--duration: must be positive, at most 1e9 steps");
  if (!f.integrator.empty()) s.integrator = f.integrator;
  if (!f.tol.empty()) {
    s.tol = parse_double("--tol", f.tol);
    if (!(s.tol >= 1e-15 && s.tol <= 1.0)) throw InputError("--tol: must lie in [1e-15, 1]");
    if (s.integrator != "rk45") throw InputError("--tol: only rk45 takes a tolerance (--integrator rk45)");
  }
  if (!f.independent.empty()) s.adaptive_partition = f.independent == "adaptive";
}

}  // namespace loopsim::cli
