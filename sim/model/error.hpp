// Error types. InputError: bad scene, mechanism or flag (exit code 2).
// SimulationError: the run cannot continue, e.g. a singular mechanism (exit 3).
// WriteError: an output file could not be written (disk full, /dev/full, a
// closed pipe); the message names the file and where it stopped (exit 1).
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

struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace loopsim
