// loopsim bench [--scenarios a,b,..] [--quick] [--out DIR] [--op-counts]:
// speed against error of every method, integrator, projection and step on the
// reference scenarios, beside the ODE world; and the paper's operation counts.
#include <chrono>
#include <cstdio>
#include <sstream>
#include <system_error>

#include "app/bench/bench_opcount.hpp"
#include "app/bench/bench_report.hpp"
#include "app/bench/bench_sweep.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "sim/pack/chain_pack.hpp"
#include "sim/model/error.hpp"
#include "sim/io/output_file.hpp"
#include "sim/io/scene_file.hpp"

#ifndef LOOPSIM_ASSETS_DIR
#define LOOPSIM_ASSETS_DIR "assets"
#endif

namespace loopsim {
namespace {

const char* kHelp =
    "usage: loopsim bench [--scenarios a,b,..] [--quick] [--out DIR] [--assets DIR]\n"
    "       loopsim bench --op-counts\n"
    "\n"
    "Runs every reference scenario (assets/scenes/) with each method\n"
    "(pcdm, hocm, ictm) x integrator (euler, symplectic-euler, rk4) x projection\n"
    "(on, off) x dt, heun and bs3 (ictm, projection on, off) x dt, rk45 (ictm,\n"
    "projection on, off) x tol at the control period,\n"
    "and the ODE world (dWorldStep, dWorldQuickStep) at the same dt, against a\n"
    "reference solution (rk4, projection on, a small dt with a halving check).\n"
    "Writes DIR/bench.csv, DIR/work_precision_<scenario>.png and DIR/report.md\n"
    "(Pareto front, cheapest run per error target, the cheapest run of each\n"
    "integrator per target, rk45 beside rk4, op counts).\n"
    "\n"
    "options:\n"
    "  --scenarios LIST  comma-separated scene names (assets/scenes/<name>.json) or\n"
    "                    files; default: shoulder-track,stewart-track,shoulder-coast,stewart-sway\n"
    "  --quick           3 steps and 2 rk45 tolerances per scenario, 0.2 s horizon\n"
    "                    (shoulder-coast 1 s; about 10 s in all)\n"
    "  --out DIR         output folder (default: bench-out)\n"
    "  --assets DIR      where scenes/ is (default: the source tree's assets)\n"
    "  --jobs N          runs at once, each on one thread, 1..256 (default 2, --quick 1)\n"
    "  --op-counts       print the operation counts of the loop-constraint methods\n"
    "                    beside the paper's Tables 1 and 2, and exit\n"
    "\n"
    "Ctrl-C (or SIGTERM) stops cleanly with exit code 130: bench.csv keeps the\n"
    "scenarios finished until then. Exit codes: 0 done, 1 writing failed,\n"
    "2 bad input (flags, scenes, LOOPSIM_SIMD, an unusable --out).\n";

constexpr int kMaxJobs = 256;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string scene_path(const std::string& assets, const std::string& name) {
  if (name.size() > 5 && name.substr(name.size() - 5) == ".json") return name;
  return assets + "/scenes/" + name + ".json";
}

// The opening of report.md: what its costs and errors are.
std::string report_intro(bool quick, int jobs) {
  std::ostringstream report;
  report << "# loopsim bench" << (quick ? " --quick" : "") << "\n\n"
         << "Cost is the median wall time per step (one thread) of " << (quick ? "one run" : "three timings (the whole run and two repeats of its first 0.1 s)")
         << "; " << jobs << " run(s) at once, each on one thread"
         << ", times steps per simulated second. Error is the largest distance between the platform's centre of mass "
            "and the reference's, sampled at common instants. closure_max: largest loop-closure gap (m); energy_err: "
            "largest |E(t) - E(0) - actuator work| (J, docs/accuracy.md); defect_worst: largest energy defect of one step "
            "relative to its energy scale (simulator.hpp). rk45's dt is its output and control grid, tol its "
            "parameter; its cost counts all its adaptive steps.\n\n";
  return report.str();
}

}  // namespace

int cmd_bench(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  std::string scen = "shoulder-track,stewart-track,shoulder-coast,stewart-sway", out = "bench-out",
              assets = LOOPSIM_ASSETS_DIR;
  args.value("--scenarios", scen);
  args.value("--out", out);
  args.value("--assets", assets);
  std::string jobs_s;
  const bool quick = args.flag("--quick");
  int jobs = quick ? 1 : 2;
  if (args.value("--jobs", jobs_s)) {
    const long n = cli::parse_long("--jobs", jobs_s);
    if (n < 1 || n > kMaxJobs)
      throw InputError("--jobs: must lie in 1.." + std::to_string(kMaxJobs) + ", got '" + jobs_s + "'");
    jobs = static_cast<int>(n);
  }
  const bool op_counts = args.flag("--op-counts");
  if (!args.positional().empty()) throw InputError("bench: unexpected argument (see loopsim bench --help)");
  if (op_counts) {
    std::fputs(op_count_report(count_operations(assets)).c_str(), stdout);
    return 0;
  }
  const std::vector<std::string> names = split(scen);
  if (names.empty()) throw InputError("--scenarios: no scenario given");
  std::vector<Scene> scenes;
  for (const std::string& n : names) scenes.push_back(load_scene(scene_path(assets, n)));
  cli::simd_from_environment();  // LOOPSIM_SIMD is checked before any output is made
  const std::string csv_path = out + "/bench.csv", report_path = out + "/report.md";
  check_output_dir("--out", out);
  const DirLock out_lock("--out", out);
  check_output_file("--out", csv_path);
  check_output_file("--out", report_path);
  for (const Scene& s : scenes) check_output_file("--out", out + "/work_precision_" + s.name + ".png");

  const auto t0 = std::chrono::steady_clock::now();
  // bench.csv is published whole (atomically) at the end or at an interrupt:
  // a failed or refused run leaves no half-written table
  std::string csv = bench_csv_header() + "\n";
  std::ostringstream report;
  report << report_intro(quick, jobs);
  InterruptGuard interrupt;
  size_t done = 0;
  try {
    for (const Scene& s : scenes) {
      BenchConfig c = bench_config(s, quick);
      c.jobs = jobs;
      const ScenarioResult r = run_scenario_bench(s, c);
      if (interrupt.interrupted()) break;  // that scenario's rows are incomplete
      for (const BenchRow& row : r.rows) csv += bench_csv_row(row) + "\n";
      write_work_precision_plot(r, out + "/work_precision_" + s.name + ".png");
      report << scenario_report(r);
      ++done;
    }
  } catch (const std::system_error& e) {  // a thread could not be started
    std::fprintf(stderr, "loopsim: error: --jobs %d: %s\n", jobs, e.what());
    return 1;
  }
  write_file_atomic(csv_path, csv);
  if (interrupt.interrupted()) {
    std::fprintf(stderr, "loopsim: bench interrupted: %s holds the %zu of %zu scenarios finished\n", csv_path.c_str(),
                 done, scenes.size());
    return 130;
  }
  report << "## Operation counts (paper Tables 1 and 2)\n\n" << op_count_report(count_operations(assets));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report << "\nWhole bench: " << secs << " s wall.\n";
  write_file_atomic(report_path, report.str());
  std::printf("bench: %zu scenarios in %.1f s -> %s, %s, %s/work_precision_*.png\n", scenes.size(), secs,
              csv_path.c_str(), report_path.c_str(), out.c_str());
  return 0;
}

}  // namespace loopsim
