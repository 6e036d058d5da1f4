// loopsim inspect SCENE: the model summary and the conditioning at the start.
// A singular start is reported too (exit code 3): the model is assembled
// without the simulator's singularity threshold and judged against it here.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "sim/model/error.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/json_reader.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {

int cmd_inspect(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs("usage: loopsim inspect SCENE | MECHANISM\n\nPrints the mechanism of SCENE: N_L, N_j, N_a, N_p, N_o, bodies,\n"
               "actuated joints, the home pose and whether the start configuration is singular.\n"
               "A mechanism file in the graph format: its bodies, joints and loops, the rank of the\n"
               "loop closure, the degrees of freedom, the redundant rows, the independent and\n"
               "dependent joints and the assembled home pose.\n",
               stdout);
    return 0;
  }
  const auto pos = args.positional();
  if (pos.size() != 1) throw InputError("inspect: expected one SCENE file (see loopsim inspect --help)");
  if (runs_on_general_path(JsonObject::parse_file(pos[0]), pos[0])) return inspect_graph(pos[0]);
  if (is_graph_scene(pos[0])) {
    const GraphScene scene = load_graph_scene(pos[0]);  // its own fields checked too
    std::printf("scene      %s (%s)\n", scene.name.c_str(), scene.file.c_str());
    return inspect_graph(scene.mechanism_file);
  }
  const Scene scene = load_scene(pos[0]);
  Scene probe = scene;
  probe.solver.singular_rcond_min = 0.0;  // only a NaN condition still refuses to assemble
  std::unique_ptr<Simulation> sim;
  std::string refused;
  try {
    sim = make_simulation(probe, cli::simd_from_environment());
  } catch (const InputError& e) {
    if (std::string(e.what()).find("is singular") == std::string::npos) throw;
    refused = e.what();
  }
  const MechanismDesc& m = scene.mechanism;
  const int n = task_dim(m.task);
  std::printf("scene      %s (%s)\n", scene.name.c_str(), scene.file.c_str());
  std::printf("mechanism  %s (%s), task space %s\n", m.name.c_str(), m.file.c_str(),
              m.task == TaskSpace::Planar ? "planar u = (x, y, theta)" : "spatial u = platform twist (v, w)");
  std::printf("sizes      N_L = %d chains, N_j = %d joints each, N_a = %d, N_p = %d, N_o = %d\n", n, n, n, n * (n - 1), n);
  std::printf("bodies     %-16s %8.4f kg\n", m.platform.name.c_str(), m.platform.mass);
  for (const auto& c : m.chains)
    for (const auto& b : c.bodies)
      std::printf("           %-16s %8.4f kg on joint %s\n", b.name.c_str(), b.mass, c.joints[b.link].name.c_str());
  std::printf("           total %.4f kg\n", total_mass(m));
  if (!sim) {
    std::printf("singular   yes (the conditioning is not a number)\n");
    std::fflush(stdout);
    throw SimulationError(refused);
  }
  const ConditionReport rep = sim->conditioning();
  std::printf("actuated  ");
  for (int r = 0; r < n; ++r) {
    const auto& j = m.chains[r].joints[m.chains[r].actuated_index()];
    std::printf(" %s.%s (%s)", m.chains[r].name.c_str(), j.name.c_str(), j.type == JointType::Revolute ? "rad" : "m");
  }
  std::printf("\nhome q_a  ");
  for (double q : rep.q_home) std::printf(" %.6f", q);
  std::printf("\nstart q_a ");
  for (double q : rep.q_start) std::printf(" %.6f", q);
  std::printf("\nconditioning at the start (reciprocal condition numbers, 1 = perfect, 0 = singular):\n");
  std::printf("  HOCM [A] %dx%d        %.3e\n", n * (n - 1), n * (n - 1), rep.rcond_A);
  std::printf("  ICTM [G_u^a] %dx%d     %.3e\n", n, n, rep.rcond_G_ua);
  std::printf("  chain Jacobians      ");
  for (double r : rep.rcond_chain) std::printf(" %.3e", r);
  const double worst = std::min(rep.rcond_A, rep.rcond_G_ua), limit = scene.solver.singular_rcond_min;
  const bool singular = !(worst >= limit);
  std::printf("\nsingular   %s\n", singular ? "yes" : "no");
  if (!singular) return 0;
  std::fflush(stdout);
  char buf[160];
  std::snprintf(buf, sizeof buf, ": field 'initial': the start is singular (reciprocal condition %.3g < "
                "singular_rcond_min %.3g)", worst, limit);
  throw SimulationError(scene.file + buf);  // exit code 3
}

}  // namespace loopsim
