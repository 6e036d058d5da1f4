// The loopsim commands. Each returns the process exit code:
// 0 success, 2 bad input (scene, mechanism, flags), 3 the simulation failed.
#pragma once

namespace loopsim {

int cmd_simulate(int argc, char** argv);
int cmd_inspect(int argc, char** argv);
int cmd_bench(int argc, char** argv);

}  // namespace loopsim
