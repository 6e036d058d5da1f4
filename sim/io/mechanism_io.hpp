// Reading mechanism files (assets/mechanisms/*.json). The format is described
// in README.md ("Mechanism files").
#pragma once

#include <string>

#include "sim/model/mechanism.hpp"

namespace loopsim {

MechanismDesc load_mechanism(const std::string& path);

}  // namespace loopsim
