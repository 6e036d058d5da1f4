// The bench's outputs (bench_report.hpp): bench.csv's rows, the work-precision
// plot and report.md's sections of one scenario, each table of the report
// from the runs that ended ok, cheapest first.
#include "app/bench/bench_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <sstream>

#include "app/bench/bench_plot.hpp"

namespace loopsim {
namespace {

using Runs = std::vector<const BenchRow*>;  // the runs that ended ok, cheapest first

const double kTargets[] = {1e-3, 1e-6, 1e-10};  // error targets, m

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string config_name(const BenchRow& r) {
  if (r.engine == "ode") return "ODE " + r.method;
  if (r.integrator == "rk45") return r.method + " rk45 tol " + g(r.tol) + " proj " + r.projection;
  return r.method + " " + r.integrator + " proj " + r.projection;
}

// The plot's series: a configuration over dt; rk45 one line over tol per dt.
std::string series_name(const BenchRow& r) {
  if (r.integrator == "rk45") return r.method + " rk45 proj " + r.projection + ", dt " + g(r.dt) + ", over tol";
  return config_name(r);
}

// A new series of the plot, drawn as `row`'s configuration is.
PlotSeries series_style(const BenchRow& row, const std::string& name) {
  PlotSeries s;
  s.label = name;
  if (row.engine == "ode") {
    s.color = row.method == "dWorldStep" ? 0xff000000u : 0xff7f7f7fu;
    s.marker = row.method == "dWorldStep" ? Marker::Diamond : Marker::Cross;
    s.thickness = 2.5f;
  } else if (row.integrator == "rk45") {
    // its own colours; a thick line over tol, one per output grid dt
    s.color = plot_color(8 + (row.projection == "on" ? 0 : 1));
    s.marker = row.dt < 5e-3 ? Marker::Diamond : Marker::Circle;
    s.thickness = row.dt < 5e-3 ? 3.0f : 2.0f;
  } else if (row.integrator == "heun" || row.integrator == "bs3") {
    // their own colours (projection: the line's thickness): heun squares, bs3 diamonds
    const bool heun = row.integrator == "heun";
    s.color = plot_color(heun ? 6 : 11);
    s.marker = heun ? Marker::Square : Marker::Diamond;
    s.thickness = row.projection == "on" ? 2.0f : 1.0f;
  } else {
    const int mi = row.method == "pcdm" ? 0 : row.method == "hocm" ? 1 : 2;
    s.color = plot_color(mi * 2 + (row.projection == "on" ? 0 : 1));
    s.marker = row.integrator == "euler" ? Marker::Circle
               : row.integrator == "rk4"  ? Marker::Triangle
                                          : Marker::Square;
    s.thickness = row.projection == "on" ? 2.0f : 1.0f;
  }
  return s;
}

void report_reference(std::ostringstream& os, const ReferenceInfo& f) {
  os << "## " << f.scenario << "\n\n";
  os << "Reference: loopsim ictm, rk4, projection on, dt = " << g(f.dt) << " s over " << g(f.duration)
     << " s; platform positions compared every " << g(f.sample_dt) << " s. Halving check: the run at dt = "
     << g(f.dt_check) << " s differs from it by at most " << g(f.halving_diff) << " m ("
     << (f.halving_diff < 1e-10 ? "below 1e-10 m: passed" : "NOT below 1e-10 m") << "). Both runs took "
     << g(f.seconds) << " s.\n\n";
}

void report_pareto_front(std::ostringstream& os, const Runs& ok) {
  os << "Pareto front (no other run is both cheaper and more accurate):\n\n";
  os << "| configuration | dt (s) | ns/step | cost (s per simulated s) | err_pos_max (m) | err_pos_final (m) | closure_max (m) | energy_err (J) |\n";
  os << "|---|---|---|---|---|---|---|---|\n";
  double best = std::numeric_limits<double>::infinity();
  for (const BenchRow* row : ok) {
    if (row->err_pos_max < best) {
      best = row->err_pos_max;
      os << "| " << config_name(*row) << " | " << g(row->dt) << " | " << g(row->ns_per_step) << " | "
         << g(row->cost_per_sim_s) << " | " << g(row->err_pos_max) << " | " << g(row->err_pos_final) << " | "
         << g(row->closure_max) << " | " << g(row->energy_err) << " |\n";
    }
  }
}

void report_ode_targets(std::ostringstream& os, const Runs& ok) {
  os << "\nCheapest run reaching each error target (largest platform position error over the run):\n\n";
  os << "| target (m) | cheapest loopsim | cost | cheapest ODE | cost | ODE / loopsim |\n|---|---|---|---|---|---|\n";
  for (double target : kTargets) {
    const BenchRow *mine = nullptr, *ode = nullptr;
    for (const BenchRow* row : ok) {
      if (row->err_pos_max > target) continue;
      if (row->engine == "ode") { if (!ode) ode = row; }
      else if (!mine) mine = row;
    }
    os << "| " << g(target) << " | ";
    if (mine) os << config_name(*mine) << ", dt " << g(mine->dt) << " | " << g(mine->cost_per_sim_s);
    else os << "none | -";
    os << " | ";
    if (ode) os << config_name(*ode) << ", dt " << g(ode->dt) << " | " << g(ode->cost_per_sim_s);
    else os << "cannot reach it at any dt tried | -";
    os << " | ";
    if (mine && ode) os << g(ode->cost_per_sim_s / mine->cost_per_sim_s) << "x";
    else os << "-";
    os << " |\n";
  }
}

// rk45 beside rk4: the cheapest of each integrator (any method, projection, dt or tol) per target
void report_rk45_targets(std::ostringstream& os, const Runs& ok) {
  os << "\nrk45 beside rk4 (cheapest run of each reaching the target; cost in s per simulated s):\n\n";
  os << "| target (m) | cheapest rk4 | cost | cheapest rk45 | cost | rk45 / rk4 |\n|---|---|---|---|---|---|\n";
  for (double target : kTargets) {
    const BenchRow *rk4 = nullptr, *rk45 = nullptr;
    for (const BenchRow* row : ok) {
      if (row->err_pos_max > target) continue;
      if (row->integrator == "rk4" && !rk4) rk4 = row;
      if (row->integrator == "rk45" && !rk45) rk45 = row;
    }
    os << "| " << g(target) << " | ";
    for (const BenchRow* row : {rk4, rk45}) {
      if (row) os << config_name(*row) << ", dt " << g(row->dt) << " | " << g(row->cost_per_sim_s) << " | ";
      else os << "none | - | ";
    }
    if (rk4 && rk45) os << g(rk45->cost_per_sim_s / rk4->cost_per_sim_s) << "x";
    else os << "-";
    os << " |\n";
  }
}

// every integrator's cheapest run per target: the front of the schemes
void report_integrator_targets(std::ostringstream& os, const Runs& ok) {
  os << "\nCheapest run of each integrator per target (any method, projection, dt or tol; cost in s per "
        "simulated s):\n\n";
  os << "| target (m) |";
  for (const auto& in : kIntegrators) os << " " << in.name << " |";
  os << "\n|---|";
  for (size_t i = 0; i < std::size(kIntegrators); ++i) os << "---|";
  os << "\n";
  for (double target : kTargets) {
    os << "| " << g(target) << " |";
    for (const auto& in : kIntegrators) {
      const char* name = in.name;
      const BenchRow* best_row = nullptr;
      for (const BenchRow* row : ok)
        if (row->engine == "loopsim" && row->integrator == name && row->err_pos_max <= target) {
          best_row = row;
          break;
        }
      if (!best_row) os << " none |";
      else if (best_row->integrator == "rk45")
        os << " dt " << g(best_row->dt) << " tol " << g(best_row->tol) << ": " << g(best_row->cost_per_sim_s) << " |";
      else
        os << " " << best_row->method << " dt " << g(best_row->dt) << (best_row->projection == "on" ? " proj" : "")
           << ": " << g(best_row->cost_per_sim_s) << " |";
    }
    os << "\n";
  }
}

// Every rk45 run (ok or not), then the worst energy defect of the fixed-step runs.
void report_rk45_runs(std::ostringstream& os, const ScenarioResult& r) {
  const ReferenceInfo& f = r.ref;
  os << "\nrk45 runs (dt: its output and control grid; steps: accepted adaptive steps per dt):\n\n";
  os << "| configuration | dt (s) | steps per dt | rejected | cost | err_pos_max (m) | energy_err (J) | "
        "defect_worst | status |\n|---|---|---|---|---|---|---|---|---|\n";
  double defect_fixed = 0;
  for (const BenchRow& row : r.rows) {
    if (row.engine == "loopsim" && row.integrator != "rk45") defect_fixed = std::max(defect_fixed, row.defect_worst);
    if (row.integrator != "rk45") continue;
    const double intervals = std::max(1.0, std::round(f.duration / row.dt));
    os << "| " << config_name(row) << " | " << g(row.dt) << " | " << g(row.rk45_steps / intervals) << " | "
       << row.rk45_rejected << " | " << g(row.cost_per_sim_s) << " | " << g(row.err_pos_max) << " | "
       << g(row.energy_err) << " | " << g(row.defect_worst) << " | " << row.status << " |\n";
  }
  os << "\nLargest relative energy defect of one step over the fixed-step runs: " << g(defect_fixed)
     << " (the check stops a run above solver.defect_max = " << g(f.defect_max) << ").\n";
}

}  // namespace

std::string bench_csv_header() {
  return "scenario,engine,method,integrator,projection,dt,tol,ns_per_step,cost_per_sim_s,err_pos_max,err_pos_final,"
         "closure_max,energy_err,defect_worst,rk45_steps,rk45_rejected,status";
}

std::string bench_csv_row(const BenchRow& r) {
  const bool rk45 = r.integrator == "rk45";
  char tol[32] = "", defect[32] = "", steps[32] = "", rejected[32] = "";
  if (rk45) {
    std::snprintf(tol, sizeof tol, "%.6g", r.tol);
    std::snprintf(steps, sizeof steps, "%ld", r.rk45_steps);
    std::snprintf(rejected, sizeof rejected, "%ld", r.rk45_rejected);
  }
  if (r.defect_worst >= 0) std::snprintf(defect, sizeof defect, "%.6g", r.defect_worst);
  char b[640];
  std::snprintf(b, sizeof b, "%s,%s,%s,%s,%s,%.6g,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%s,%s,%s", r.scenario.c_str(),
                r.engine.c_str(), r.method.c_str(), r.integrator.c_str(), r.projection.c_str(), r.dt, tol,
                r.ns_per_step, r.cost_per_sim_s, r.err_pos_max, r.err_pos_final, r.closure_max, r.energy_err, defect,
                steps, rejected, r.status.c_str());
  return b;
}

void write_work_precision_plot(const ScenarioResult& r, const std::string& path) {
  LogLogPlot p;
  p.title = "work-precision: " + r.ref.scenario + " (" + g(r.ref.duration) + " s simulated; reference rk4 dt " +
            g(r.ref.dt) + " s)";
  p.x_label = "computation time per simulated second (s/s), one thread";
  p.y_label = "largest platform position error (m)";
  p.y_lines = {1e-3, 1e-6, 1e-10};
  std::vector<std::string> names;
  for (const BenchRow& row : r.rows) {
    const std::string n = series_name(row);
    auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end()) {
      names.push_back(n);
      p.series.push_back(series_style(row, n));
      it = names.end() - 1;
    }
    if (row.status == "ok")
      p.series[it - names.begin()].points.push_back({row.cost_per_sim_s, std::max(row.err_pos_max, 1e-16)});
  }
  write_loglog_png(p, path);
}

std::string scenario_report(const ScenarioResult& r) {
  std::ostringstream os;
  const ReferenceInfo& f = r.ref;
  report_reference(os, f);
  Runs ok;
  int bad = 0;
  for (const BenchRow& row : r.rows) {
    if (row.status == "ok") ok.push_back(&row);
    else ++bad;
  }
  os << r.rows.size() << " runs, " << bad
     << " not ok (diverged, nan, singular, defect, limit or tol; listed in bench.csv).\n\n";
  std::sort(ok.begin(), ok.end(), [](const BenchRow* a, const BenchRow* b) { return a->cost_per_sim_s < b->cost_per_sim_s; });
  report_pareto_front(os, ok);
  report_ode_targets(os, ok);
  report_rk45_targets(os, ok);
  report_integrator_targets(os, ok);
  report_rk45_runs(os, r);
  os << "\n![work-precision " << f.scenario << "](work_precision_" << f.scenario << ".png)\n\n";
  return os.str();
}

}  // namespace loopsim
