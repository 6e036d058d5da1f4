// A graph scene (sim/io/graph_scene.hpp) at its start, as simulate, render
// and view run it: the mechanism assembled from its home (and home targets),
// the scene's step and integrator, and the initial rates it names
// (GraphSimulator::set_joint_rates: the least-norm closed rates matching them).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "sim/io/graph_scene.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {

// The scene's "initial.rates" as (tree joint index, rate).
inline std::vector<std::pair<int, double>> graph_initial_rates(const GraphScene& s) {
  const GraphMechanism& g = s.mechanism.mechanism;
  std::vector<std::pair<int, double>> given;
  for (const auto& [name, v] : s.initial_rates)
    for (int j = 0; j < g.coordinates(); ++j)
      if (g.joints[j].name == name) given.emplace_back(j, v);
  return given;
}

// InputError or SimulationError where the scene cannot start (GraphSimulator).
inline std::unique_ptr<GraphSimulator> start_graph_simulator(const GraphScene& s) {
  const GraphMechanism& g = s.mechanism.mechanism;
  auto sim = std::make_unique<GraphSimulator>(g, s.gravity, s.dt, s.mechanism.home, GraphSettings{},
                                              s.mechanism.home_targets);
  if (s.integrator == "rk45") sim->use_rk45(s.tol);
  sim->set_adaptive_partition(s.adaptive_partition);
  sim->set_joint_rates(graph_initial_rates(s));
  return sim;
}

}  // namespace loopsim
