// Error types. InputError: bad scene, mechanism or flag (exit code 2).
// SimulationError: the run cannot continue, e.g. a singular mechanism (exit 3).
#pragma once

#include <stdexcept>
#include <string>

namespace loopsim {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace loopsim
