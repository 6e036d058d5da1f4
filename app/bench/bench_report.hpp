// The outputs of `loopsim bench` from the sweep's results (bench_sweep.hpp):
// the rows of bench.csv, the work-precision plot of each scenario and its
// sections of report.md.
#pragma once

#include <string>

#include "app/bench/bench_sweep.hpp"

namespace loopsim {

std::string bench_csv_header();
std::string bench_csv_row(const BenchRow& r);

// DIR/work_precision_<scenario>.png
void write_work_precision_plot(const ScenarioResult& r, const std::string& path);

// The per-scenario sections of report.md: reference, Pareto front, targets.
std::string scenario_report(const ScenarioResult& r);

}  // namespace loopsim
