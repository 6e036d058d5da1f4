#include "sim/model/ode_settings.hpp"

#include <cmath>
#include <cstdlib>

#include "sim/model/error.hpp"
#include "sim/io/json_reader.hpp"

namespace loopsim {

const char* ode_stepper_name(OdeStepper s) { return s == OdeStepper::World ? "world" : "quick"; }
const char* ode_drive_name(OdeDrive d) { return d == OdeDrive::Law ? "law" : "replay"; }

bool parse_ode_stepper(const std::string& s, OdeStepper& out) {
  if (s == "world") out = OdeStepper::World;
  else if (s == "quick") out = OdeStepper::Quick;
  else return false;
  return true;
}

bool parse_ode_drive(const std::string& s, OdeDrive& out) {
  if (s == "law") out = OdeDrive::Law;
  else if (s == "replay") out = OdeDrive::Replay;
  else return false;
  return true;
}

namespace {

const char* kErpRange = "must be in [0, 1]";
const char* kCfmRange = "must not be negative";
const char* kIterRange = "must be a whole number in 1..10000";

bool erp_ok(double x) { return x >= 0.0 && x <= 1.0; }
bool cfm_ok(double x) { return x >= 0.0 && std::isfinite(x); }
bool iterations_ok(double x) { return x >= 1.0 && x == std::floor(x) && x <= 10000.0; }

double flag_number(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x) || std::fpclassify(x) == FP_SUBNORMAL)
    throw InputError(flag + ": not a number: '" + v + "'");
  return x;
}

}  // namespace

OdeSettings read_ode_settings(JsonObject o) {
  OdeSettings s;
  if (o.has("stepper") && !parse_ode_stepper(o.string("stepper"), s.stepper))
    o.fail("stepper", "unknown stepper '" + o.string("stepper") + "' (world, quick)");
  if (o.has("iterations")) {
    const double n = o.number("iterations");
    if (!iterations_ok(n)) o.fail("iterations", kIterRange);
    s.iterations = static_cast<int>(n);
  }
  if (o.has("erp")) {
    s.erp = o.number("erp");
    if (!erp_ok(s.erp)) o.fail("erp", kErpRange);
  }
  if (o.has("cfm")) {
    s.cfm = o.number("cfm");
    if (!cfm_ok(s.cfm)) o.fail("cfm", kCfmRange);
  }
  if (o.has("dt")) s.dt = o.positive("dt");
  if (o.has("drive") && !parse_ode_drive(o.string("drive"), s.drive))
    o.fail("drive", "unknown drive '" + o.string("drive") + "' (law, replay)");
  o.finish();
  return s;
}

void apply_ode_flags(const OdeFlags& f, OdeSettings& s) {
  if (!f.stepper.empty() && !parse_ode_stepper(f.stepper, s.stepper))
    throw InputError("--ode-stepper: unknown stepper '" + f.stepper + "' (world, quick)");
  if (!f.iterations.empty()) {
    const double n = flag_number("--ode-iterations", f.iterations);
    if (!iterations_ok(n)) throw InputError(std::string("--ode-iterations: ") + kIterRange + ", got '" + f.iterations + "'");
    s.iterations = static_cast<int>(n);
  }
  if (!f.erp.empty()) {
    s.erp = flag_number("--ode-erp", f.erp);
    if (!erp_ok(s.erp)) throw InputError(std::string("--ode-erp: ") + kErpRange + ", got '" + f.erp + "'");
  }
  if (!f.cfm.empty()) {
    s.cfm = flag_number("--ode-cfm", f.cfm);
    if (!cfm_ok(s.cfm)) throw InputError(std::string("--ode-cfm: ") + kCfmRange + ", got '" + f.cfm + "'");
  }
  if (!f.dt.empty()) {
    s.dt = flag_number("--ode-dt", f.dt);
    if (!(s.dt > 0.0)) throw InputError("--ode-dt: must be positive, got '" + f.dt + "'");
  }
  if (!f.drive.empty() && !parse_ode_drive(f.drive, s.drive))
    throw InputError("--ode-drive: unknown drive '" + f.drive + "' (law, replay)");
}

}  // namespace loopsim
