// Operation counts of the loop-constraint methods (the paper's Tables 1 and 2)
// measured by running the simulation's own templated code with the counting
// scalar (sim/math/op_count.hpp).
#pragma once

#include <string>
#include <vector>

#include "sim/math/op_count.hpp"

namespace loopsim {

struct OpStep {
  std::string name;
  bool paper = false;    // one of the steps the paper's Table 1 counts
  bool per_chain = false;  // done once per chain, independently (parallel: count one)
  OpCounts ops;
};

struct MethodOps {
  std::string mechanism;  // "shoulder" / "stewart"
  std::string method;     // "pcdm" / "hocm" / "ictm"
  int n = 0;              // N = N_L = N_j = N_o = N_a; N_p = N (N - 1)
  std::vector<OpStep> steps;   // in execution order, kinematics included
  OpCounts paper_steps;        // sum over the paper's steps
  OpCounts paper_parallel;     // the same with per-chain steps counted once
  OpCounts everything;         // all steps from joint angles to G_a^phi and (Gdot_a^phi qdot_a)
  OpCounts loop_only;          // all steps of the method itself (no FK, no Jacobians, no H)
  OpCounts checked_total;      // the production functions run as a whole (must equal the method's steps)
  std::string factorizations;  // e.g. "1 LU 6x6"
  double paper_mul = 0, paper_add = 0, paper_mul_par = 0, paper_add_par = 0;
  std::string paper_factorizations;
};

// Counts for both mechanisms (scene files under assets_dir/scenes) and all
// three methods, at a moving state of the tracking scenes.
std::vector<MethodOps> count_operations(const std::string& assets_dir);

// Markdown tables: the summary beside the paper, the step-by-step detail, and
// the explanation of the differences.
std::string op_count_report(const std::vector<MethodOps>& ops);

}  // namespace loopsim
