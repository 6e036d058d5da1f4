// Torque histories for the "csv" actuator law (sim/model/actuator.hpp).
#pragma once

#include <string>

#include "sim/model/actuator.hpp"

namespace loopsim {

// Reads a torque history: a header line, then rows "t, tau_a0, ..., tau_a{n-1}"
// (more columns may follow and are ignored; a simulate CSV works as input).
// Every cell is a finite number, the first row is at t = 0 and t increases
// strictly; at most 64 MiB and 1e6 rows.
void load_torque_csv(ActuatorLaw& law, const std::string& path, int n_actuators);

}  // namespace loopsim
