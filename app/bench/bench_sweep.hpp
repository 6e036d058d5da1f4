// `loopsim bench`: the work-precision sweep of the reference scenarios
// (assets/scenes/) over method x integrator x projection x dt and
// the ODE world, against a reference solution computed by loopsim itself.
// Its CSV, plot and report: bench_report.hpp.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/scene.hpp"

namespace loopsim {

struct BenchRow {
  std::string scenario, engine, method, integrator, projection;
  double dt = 0;   // the step; for rk45 the output and control grid (its adaptive steps are inside)
  double tol = 0;  // rk45's --tol; 0 (an empty CSV cell) for the fixed-step integrators and the ODE world
  double ns_per_step = 0, cost_per_sim_s = 0;
  double err_pos_max = 0, err_pos_final = 0, closure_max = 0, energy_err = 0;
  // largest relative energy defect of one step (Simulation::defect_worst; -1: the ODE world, empty in the CSV)
  double defect_worst = -1;
  long rk45_steps = 0, rk45_rejected = 0;  // accepted and rejected adaptive steps of the tracked run (rk45 only)
  // ok | diverged | nan | singular | defect (the energy-defect check stopped it) | limit (a joint left its
  // range) | tol (rk45 could not meet its tolerance)
  std::string status = "ok";
  std::string note;  // why a run stopped (not in the CSV)
};

struct ReferenceInfo {
  std::string scenario;
  double dt = 0, dt_check = 0;  // reference step and the doubled step of the halving check
  double halving_diff = 0;      // largest platform position difference between the two, m
  double duration = 0, sample_dt = 0;
  double seconds = 0;           // wall time of both reference runs
  double defect_max = 0;        // the scene's solver.defect_max: the energy-defect check's limit
};

struct BenchConfig {
  std::vector<double> dts;
  std::vector<double> rk45_dts;   // rk45's output grid: the control period (unactuated: also a coarser one)
  std::vector<double> rk45_tols;  // its parameter
  double duration = 0, sample_dt = 0;
  double ref_dt = 0;
  int repeats = 3;           // timing repeats (the median is reported)
  double repeat_window = 0;  // simulated seconds of each extra timing repeat
  int jobs = 1;              // runs at once (each on one thread)
};

// The sweep settings of one scenario (quick: fewer steps, shorter horizon).
BenchConfig bench_config(const Scene& s, bool quick);

struct ScenarioResult {
  ReferenceInfo ref;
  std::vector<BenchRow> rows;
};

// Runs everything for one scenario; progress lines go to stderr.
ScenarioResult run_scenario_bench(const Scene& s, const BenchConfig& c);

}  // namespace loopsim
