// Settings of the ODE comparison world (ode_world.hpp): the "ode" section of a
// scene and the matching --ode-* flags. Plain data; no ODE header here.
//
//   "ode": { "stepper": "world" | "quick", "iterations": 20,
//            "erp": 0.2, "cfm": 1e-10, "dt": 1e-4, "drive": "law" | "replay" }
#pragma once

#include <string>

namespace loopsim {

class JsonObject;

enum class OdeStepper { World, Quick };  // dWorldStep (direct) or dWorldQuickStep (iterative)
enum class OdeDrive { Law, Replay };     // the scene's law on the ODE state, or the minimal model's efforts

struct OdeSettings {
  OdeStepper stepper = OdeStepper::World;
  int iterations = 20;  // dWorldQuickStep iterations
  double erp = 0.2;     // error reduction parameter, 0..1
  double cfm = 1e-10;   // constraint force mixing; > 0 keeps the redundant planar loops solvable
  double dt = 0.0;      // ODE step, s; 0: the minimal model's dt
  OdeDrive drive = OdeDrive::Law;
};

OdeSettings read_ode_settings(JsonObject o);

const char* ode_stepper_name(OdeStepper s);
const char* ode_drive_name(OdeDrive d);
bool parse_ode_stepper(const std::string& s, OdeStepper& out);
bool parse_ode_drive(const std::string& s, OdeDrive& out);

// --ode-stepper, --ode-iterations, --ode-erp, --ode-cfm, --ode-dt, --ode-drive as
// given on the command line (empty: not given); applied over the scene's section.
struct OdeFlags {
  std::string stepper, iterations, erp, cfm, dt, drive;
};
void apply_ode_flags(const OdeFlags& f, OdeSettings& s);

}  // namespace loopsim
