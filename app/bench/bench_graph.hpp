// `loopsim bench` on the general path (graph mechanisms): the time of one
// forward-dynamics evaluation at a moving state and of one rk4 step with the
// closure projection, for the graph scenes and mechanism files
// (--graph, or a graph scene among --scenarios) and for the two families of
// sim/model/graph_families.hpp (--scaling: a ladder of k = 1..16 four-bar
// loops, a platform on N = 3..12 UPS legs). The microbenchmark
// (tests/benchmarks/microbench.cpp) times the same cases.
//
// Operation counts: the general path is written for double (dynamic-size
// Eigen), not templated on the scalar as the fast path's kernels are, so the
// counting scalar of sim/math/op_count.hpp cannot run through it. What is
// reported instead are the sizes that set its cost (tree joints n, closure
// rows m, their rank r, the DOF f = n - r) and the factorisations of one
// evaluation (graph_cost_note).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sim/model/graph_families.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim {

// A simulator at its start state (rk4 at its dt) and the efforts of each
// step: a scene's law, or joint springs to a home pose.
struct GraphCase {
  GraphCase(std::string name_, std::string source_, GraphSimulator sim_, const Eigen::Vector3d& gravity_)
      : name(std::move(name_)), source(std::move(source_)), sim(std::move(sim_)), gravity(gravity_) {}
  std::string name;    // the scene's, the mechanism's, or the family member's
  std::string source;  // the mechanism file's name, or the family
  GraphSimulator sim;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  std::optional<GraphEfforts> law;
  Eigen::VectorXd stiffness, home;  // no law: tau = -stiffness .* (q - home)
  long max_steps = 0;               // a scene's steps over its duration (0: no bound)
};

// A graph scene as `loopsim simulate` runs it (its gravity, dt, initial rates
// and law), stepped with rk4 whatever its integrator.
GraphCase graph_scene_case(const std::string& path);
// A mechanism file that runs on the general path, or any chain-format file as
// a graph: at its assembled home, no gravity, no efforts, every independent
// rate 0.5 rad/s (or m/s).
GraphCase graph_mechanism_case(const std::string& path);
GraphCase graph_family_case(const std::string& name, const GraphFamilyMember& f, double dt = 1e-3);

// The efforts of the next step at sim's state (sim a copy of c.sim, law a
// copy of c.law, both stepped along): the law's, or the springs'.
void graph_case_efforts(const GraphCase& c, GraphSimulator& sim, std::optional<GraphEfforts>& law,
                        Eigen::VectorXd& tau);

// Whether the file at `path` is a mechanism file (no "mechanism" field) that
// graph_mechanism_case takes.
bool is_mechanism_file(const std::string& path);

struct GraphBenchCounts {
  int evals = 1000;  // evaluations per repeat
  int steps = 500;   // steps per repeat (at most a scene's own)
  int repeats = 5;
};

struct GraphTiming {
  std::string name, source;
  int joints = 0, loops = 0, rows = 0, rank = 0, dof = 0;
  double dt = 0;
  int steps = 0;                  // steps per repeat
  double us_eval = 0, us_step = 0;  // medians over the repeats, microseconds
  double eval_spread = 0, step_spread = 0;  // (largest - smallest) / median over the repeats
};

// Every repeat steps a copy of c.sim from its start state (only sim.step is
// timed, not the efforts); then the evaluations run at the first repeat's
// end state. Progress is not printed.
GraphTiming time_graph_case(const GraphCase& c, const GraphBenchCounts& n);

// Markdown: one row per timing; `first` heads the name column.
std::string graph_timing_table(const std::vector<GraphTiming>& t, const std::string& first = "scene");
// The families' tables with the growth exponents between sizes.
std::string graph_scaling_table(const std::vector<GraphTiming>& ladder, const std::vector<GraphTiming>& platform);
// What the figures are: the machine, the counts, what an evaluation factorises.
std::string graph_cost_note(const GraphBenchCounts& n);

std::string graph_csv_header();
std::string graph_csv_row(const GraphTiming& t);

// The CPU's model name (/proc/cpuinfo), or "unknown CPU".
std::string cpu_model_name();

}  // namespace loopsim
