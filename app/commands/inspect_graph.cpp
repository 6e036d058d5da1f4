// loopsim inspect MECHANISM for a mechanism file in the graph format
// (sim/io/graph_io.hpp): bodies and joints, what each loop holds, the rank of
// the loop closure at the home pose and the degrees of freedom it leaves, the
// rows it finds redundant (dropped), and the independent and dependent
// coordinates. For a joint graph, the cuts loopsim chose and why, a line per
// loop. No assembly (the loops do not close from the file's homes) is
// exit 3 with the closest residual; no freedom at all is bad input (exit 2).
#include <cstdio>
#include <string>

#include "app/commands.hpp"
#include "sim/algorithm/graph_assembly.hpp"
#include "sim/algorithm/graph_partition.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/model/error.hpp"

namespace loopsim {
namespace {

// Row r of A as "loop.row" (the cut and what the row holds).
std::string row_name(const GraphMechanism& g, int r) {
  for (const GraphCut& c : g.cuts) {
    if (r < cut_rows(c.kind)) return c.name + "." + cut_row_name(c.kind, r);
    r -= cut_rows(c.kind);
  }
  return "?";
}

std::string joint_list(const GraphMechanism& g, const std::vector<int>& joints) {
  std::string s;
  for (int j : joints) s += (s.empty() ? "" : " ") + g.joints[j].name;
  return s.empty() ? "(none)" : s;
}

// A joint graph's chosen cuts: what each cut closes and the tree joints of its loop.
void print_chosen_cuts(const GraphFile& file) {
  const GraphMechanism& g = file.mechanism;
  std::printf("cuts       chosen by loopsim: %zu of %zu joints, the tree grown from the ground by actuated joints "
              "first, then breadth first, then file order\n",
              file.chosen_cuts.size(), file.chosen_cuts.size() + g.joints.size());
  for (size_t k = 0; k < file.chosen_cuts.size(); ++k) {
    const ChosenCut& c = file.chosen_cuts[k];
    std::string loop;
    for (const std::string& j : c.loop) loop += " " + j;
    std::printf("  %-14s %s, %s; closes the loop through%s\n", c.joint.c_str(), c.type.c_str(),
                c.carries ? "cut: both its bodies were in the tree before it came up"
                          : "cut: only a 1-DOF joint can be a tree joint",
                loop.c_str());
  }
}

void print_structure(const GraphMechanism& g, const std::string& path, bool chain_format) {
  std::printf("mechanism  %s (%s), %s\n", g.name.c_str(), path.c_str(),
              chain_format ? "chain format, not fully parallel: the general path (joints named chain/joint)"
                           : "graph format");
  std::printf("bodies     %zu moving, ground '%s'\n", g.bodies.size() - 1, g.bodies[0].name.c_str());
  for (const GraphJoint& j : g.joints)
    std::printf("  %-14s %8.4f kg on %-9s %s from %s%s\n", g.bodies[j.child].name.c_str(), g.bodies[j.child].mass,
                j.type == JointType::Revolute ? "revolute" : "prismatic", j.name.c_str(),
                g.bodies[j.parent].name.c_str(), j.actuated ? " (actuated)" : "");
  std::printf("loops      %zu, %d closure rows\n", g.cuts.size(), g.constraint_rows());
  for (const GraphCut& c : g.cuts)
    std::printf("  %-14s %s (%d rows) between %s and %s\n", c.name.c_str(), cut_kind_name(c.kind), cut_rows(c.kind),
                g.bodies[c.body_a].name.c_str(), g.bodies[c.body_b].name.c_str());
}

}  // namespace

int inspect_graph(const std::string& path) {
  GraphFile file = load_graph_file(path);
  const GraphMechanism& g = file.mechanism;
  GraphData d = make_graph_data(g);
  print_structure(g, path, !file.home_targets.empty());
  if (file.joint_graph) print_chosen_cuts(file);
  Eigen::VectorXd q = file.home;
  if (!file.home_targets.empty()) {
    const GraphReachResult reach = graph_reach_targets(g, file.home_targets, q);
    std::printf("home       each chain towards the platform's home pose from its seeds: largest residual %.2e\n",
                reach.residual);
  }
  graph_positions(g, d, q);
  graph_constraints(g, d, false);
  graph_constraint_rank(d);
  std::printf("rank       %d of %d rows at the home guess; %d joints - %d = %d degrees of freedom\n", d.rank, d.m, d.n,
              d.rank, d.dof);
  if (!d.redundant_rows.empty()) {
    std::printf("redundant  %zu rows, dropped (they hold wherever the others do):", d.redundant_rows.size());
    for (int r : d.redundant_rows) std::printf(" %s", row_name(g, r).c_str());
    std::printf("\n");
  }
  if (d.dof <= 0) {
    std::fflush(stdout);
    throw InputError(path + ": field 'loops': the mechanism cannot move: " + std::to_string(d.n) + " joints, " +
                     std::to_string(d.rank) + " independent closure rows");
  }
  graph_partition(g, d);  // SimulationError where the actuated joints cannot be independent
  int actuated = 0;
  for (const GraphJoint& j : g.joints) actuated += j.actuated;
  if (actuated > d.dof)
    std::printf("actuation  %d actuated joints over %d DOF: redundant by %d (a pd law's efforts are distributed by "
                "minimum weighted norm, eqs 56-59)\n", actuated, d.dof, actuated - d.dof);
  else if (actuated < d.dof)
    std::printf("actuation  %d actuated joints, %d DOF: %d passive freedom%s\n", actuated, d.dof, d.dof - actuated,
                d.dof - actuated == 1 ? "" : "s");
  else
    std::printf("actuation  %d actuated joints, %d DOF\n", actuated, d.dof);
  std::printf("method     general path on every loop: each cut's position constraints and their derivatives in "
              "closed form (PCDM, 3.1), G and g from the dependent columns\n");
  std::printf("independent %s\n", joint_list(g, d.indep).c_str());
  std::printf("dependent   %s\n", joint_list(g, d.dep).c_str());
  const GraphClosureResult r = graph_close_loops(g, d, q);
  if (!r.converged) {
    std::fflush(stdout);
    char buf[200];
    std::snprintf(buf, sizeof buf, ": no assembly from the joints' \"home\" guesses (independent ones held); closest "
                  "residual %.3g after %d Newton steps", r.residual, r.iterations);
    throw SimulationError(path + buf);
  }
  std::printf("home q    ");
  for (int j = 0; j < d.n; ++j) std::printf(" %s=%.6f", g.joints[j].name.c_str(), q[j]);
  graph_constraint_rank(d);
  std::printf("\nassembled  closure residual %.2e, rank %d, %d degrees of freedom\n", r.residual, d.rank, d.dof);
  return 0;
}

}  // namespace loopsim
