// The loopsim commands. Each returns the process exit code:
// 0 success, 2 bad input (scene, mechanism, flags), 3 the simulation failed
// (render also: 1 writing failed, 130 interrupted).
#pragma once

namespace loopsim {

int cmd_simulate(int argc, char** argv);
int cmd_inspect(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_render(int argc, char** argv);
// Executes loopsim-view (app/view/), the window, with the same arguments.
int cmd_view(int argc, char** argv);

class Simulation;
// One stderr line per check that warned (simulator.hpp: energy defect, joint ranges).
void print_warnings(const Simulation& sim);

}  // namespace loopsim
