// Reading mechanism files (assets/mechanisms/*.json). The format is described
// in README.md ("Mechanism files").
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sim/model/mechanism.hpp"

namespace loopsim {

// A fully parallel mechanism (N_L = N_j = N_o chains, one actuated joint
// each: the fast path's); any other InputError names the file and field.
MechanismDesc load_mechanism(const std::string& path);

// A mechanism in the chain format with any number of chains of any length
// and any actuated joints (validate_chains), for the general path.
MechanismDesc read_chain_mechanism(const nlohmann::json& j, const std::string& path);

}  // namespace loopsim
