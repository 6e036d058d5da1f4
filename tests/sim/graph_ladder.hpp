// The ladder of k four-bar loops (sim/model/graph_families.hpp) under the
// names the graph tests use.
#pragma once

#include "sim/model/graph_families.hpp"

namespace loopsim::test {

inline GraphMechanism ladder(int k) { return four_bar_ladder(k); }
inline Eigen::VectorXd ladder_home(int k) { return four_bar_ladder_home(k); }

}  // namespace loopsim::test
