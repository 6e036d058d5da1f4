// loopsim bench [--scenarios a,b,..] [--quick] [--out DIR] [--op-counts]
//               [--graph] [--scaling] [--evals N] [--steps N] [--repeats N]:
// speed against error of every method, integrator, projection and step on the
// reference scenarios, beside the ODE world; the paper's operation counts;
// and the general path's time per evaluation and per step on graph scenes,
// graph mechanisms and the two families of sim/model/graph_families.hpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "app/bench/bench_graph.hpp"
#include "app/bench/bench_opcount.hpp"
#include "app/bench/bench_report.hpp"
#include "app/bench/bench_sweep.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "sim/pack/chain_pack.hpp"
#include "sim/model/error.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/output_file.hpp"
#include "sim/io/scene_file.hpp"

#ifndef LOOPSIM_ASSETS_DIR
#define LOOPSIM_ASSETS_DIR "assets"
#endif

namespace loopsim {
namespace {

const char* kHelp =
    "usage: loopsim bench [--scenarios a,b,..] [--quick] [--out DIR] [--assets DIR]\n"
    "       loopsim bench --graph [--scenarios a,b,..] [--scaling] [--evals N] [--steps N] [--repeats N]\n"
    "       loopsim bench --scaling [--evals N] [--steps N] [--repeats N]\n"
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
    "A graph scene (or a mechanism file) among the scenarios runs on the general\n"
    "path: the time of one forward-dynamics evaluation at a moving state and of\n"
    "one rk4 step with the closure projection (at the scene's dt, under its law;\n"
    "only the step is timed), medians over repeats, with the mechanism's sizes.\n"
    "Those rows go to DIR/graph.csv, report.md and a table on stdout; bench.csv\n"
    "and the plots hold the chain scenes only.\n"
    "\n"
    "options:\n"
    "  --scenarios LIST  comma-separated scene names (assets/scenes/<name>.json, else\n"
    "                    assets/mechanisms/<name>.json) or files; default:\n"
    "                    shoulder-track,stewart-track,shoulder-coast,stewart-sway\n"
    "  --quick           3 steps and 2 rk45 tolerances per scenario, 0.2 s horizon\n"
    "                    (shoulder-coast 1 s; about 10 s in all); graph scenes: 3\n"
    "                    repeats of 100 steps and 200 evaluations\n"
    "  --out DIR         output folder (default: bench-out)\n"
    "  --assets DIR      where scenes/ and mechanisms/ are (default: the source tree's assets)\n"
    "  --jobs N          runs at once, each on one thread, 1..256 (default 2, --quick 1)\n"
    "  --op-counts       print the operation counts of the loop-constraint methods\n"
    "                    beside the paper's Tables 1 and 2, and exit\n"
    "  --graph           print the general path's table for the scenarios (default:\n"
    "                    every shipped graph scene) and exit; a mechanism file is\n"
    "                    timed at its home, without gravity or efforts, every\n"
    "                    independent rate 0.5 (a chain-format file as a graph);\n"
    "                    a scene of a fully parallel mechanism is refused\n"
    "  --scaling         print how the general path's cost grows with the loops and\n"
    "                    exit: a ladder of k = 1..16 four-bar loops and a platform on\n"
    "                    N = 3..12 UPS legs (sim/model/graph_families.hpp)\n"
    "  --evals N         evaluations per repeat, 1..10000000 (default 1000)\n"
    "  --steps N         steps per repeat, 1..1000000, at most a scene's duration (default 500)\n"
    "  --repeats N       repeats, 1..100 (default 5); the median is reported\n"
    "\n"
    "Ctrl-C (or SIGTERM) stops cleanly with exit code 130: bench.csv keeps the\n"
    "scenarios finished until then. Exit codes: 0 done, 1 writing failed,\n"
    "2 bad input (flags, scenes, LOOPSIM_SIMD, an unusable --out), 3 a graph\n"
    "mechanism's simulation stopped (a singular pose).\n";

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
  const std::string scene = assets + "/scenes/" + name + ".json", mechanism = assets + "/mechanisms/" + name + ".json";
  std::error_code ec;
  return !std::filesystem::exists(scene, ec) && std::filesystem::exists(mechanism, ec) ? mechanism : scene;
}

// Every shipped scene whose mechanism runs on the general path, by name.
std::vector<std::string> shipped_graph_scenes(const std::string& assets) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(assets + "/scenes", ec))
    if (e.path().extension() == ".json" && is_graph_scene(e.path().string())) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError("--graph: no graph scene under " + assets + "/scenes");
  return out;
}

// A count flag's value in 1..max.
int count_flag(cli::Args& args, const char* flag, long max, int fallback) {
  std::string v;
  if (!args.value(flag, v)) return fallback;
  const long n = cli::parse_long(flag, v);
  if (n < 1 || n > max) throw InputError(std::string(flag) + ": must lie in 1.." + std::to_string(max) + ", got '" + v + "'");
  return static_cast<int>(n);
}

// A graph scene or mechanism file, ready to time; a chain scene is not one.
bool is_graph_input(const std::string& path) { return is_mechanism_file(path) || is_graph_scene(path); }
GraphCase graph_case(const std::string& path) {
  return is_mechanism_file(path) ? graph_mechanism_case(path) : graph_scene_case(path);
}

std::vector<GraphTiming> time_cases(const std::vector<GraphCase>& cases, const GraphBenchCounts& n,
                                    const InterruptGuard* interrupt = nullptr) {
  std::vector<GraphTiming> out;
  for (const GraphCase& c : cases) {
    if (interrupt && interrupt->interrupted()) break;
    std::fprintf(stderr, "bench: general path, %s\n", c.name.c_str());
    out.push_back(time_graph_case(c, n));
  }
  return out;
}

// The --scaling tables.
std::string scaling_report(const GraphBenchCounts& n) {
  std::vector<GraphCase> ladder, platform;
  for (int k = 1; k <= 16; ++k) ladder.push_back(graph_family_case("ladder-" + std::to_string(k), four_bar_ladder_member(k)));
  for (int legs = 3; legs <= 12; ++legs)
    platform.push_back(graph_family_case("ups-" + std::to_string(legs), ups_platform_member(legs)));
  return graph_scaling_table(time_cases(ladder, n), time_cases(platform, n));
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
  const bool scen_given = args.value("--scenarios", scen);
  const bool out_given = args.value("--out", out);
  args.value("--assets", assets);
  std::string jobs_s;
  const bool quick = args.flag("--quick");
  int jobs = quick ? 1 : 2;
  const bool jobs_given = args.value("--jobs", jobs_s);
  if (jobs_given) {
    const long n = cli::parse_long("--jobs", jobs_s);
    if (n < 1 || n > kMaxJobs)
      throw InputError("--jobs: must lie in 1.." + std::to_string(kMaxJobs) + ", got '" + jobs_s + "'");
    jobs = static_cast<int>(n);
  }
  const bool op_counts = args.flag("--op-counts"), graph = args.flag("--graph"), scaling = args.flag("--scaling");
  GraphBenchCounts counts;
  if (quick) counts = GraphBenchCounts{200, 100, 3};
  counts.evals = count_flag(args, "--evals", 10000000, counts.evals);
  counts.steps = count_flag(args, "--steps", 1000000, counts.steps);
  counts.repeats = count_flag(args, "--repeats", 100, counts.repeats);
  if (!args.positional().empty()) throw InputError("bench: unexpected argument (see loopsim bench --help)");
  if (op_counts && (graph || scaling)) throw InputError("--op-counts: prints the fast path's counts alone, without --graph or --scaling");
  if (op_counts) {
    std::fputs(op_count_report(count_operations(assets)).c_str(), stdout);
    return 0;
  }
  const std::vector<std::string> names = split(scen);
  if (names.empty()) throw InputError("--scenarios: no scenario given");
  if (graph || scaling) {
    if (out_given || jobs_given)
      throw InputError(std::string(out_given ? "--out" : "--jobs") + ": --graph and --scaling print their tables and write no file");
    if (scaling && scen_given && !graph) throw InputError("--scenarios: --scaling times its own families; add --graph to time scenes too");
    std::vector<GraphCase> cases;
    if (graph) {
      std::vector<std::string> paths;
      if (scen_given)
        for (const std::string& n : names) paths.push_back(scene_path(assets, n));
      else
        paths = shipped_graph_scenes(assets);
      for (const std::string& p : paths) {
        if (!is_graph_input(p)) {
          load_scene(p);  // its own error where it is no scene at all
          throw InputError("--graph: " + p + ": a scene of a fully parallel mechanism runs on the fast path; bench it "
                           "without --graph, or give its mechanism file to time it as a graph");
        }
        cases.push_back(graph_case(p));
      }
    }
    cli::simd_from_environment();
    std::string text = "# loopsim bench:" + std::string(graph ? " --graph" : "") + (scaling ? " --scaling" : "") +
                       " (the general path)\n\n" + graph_cost_note(counts) + "\n";
    if (graph) text += graph_timing_table(time_cases(cases, counts), "scene") + "\n";
    if (scaling) text += scaling_report(counts);
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  std::vector<Scene> scenes;
  std::vector<GraphCase> graph_cases;
  for (const std::string& n : names) {
    const std::string p = scene_path(assets, n);
    if (is_graph_input(p))
      graph_cases.push_back(graph_case(p));
    else
      scenes.push_back(load_scene(p));
  }
  cli::simd_from_environment();  // LOOPSIM_SIMD is checked before any output is made
  const std::string csv_path = out + "/bench.csv", report_path = out + "/report.md", graph_path = out + "/graph.csv";
  check_output_dir("--out", out);
  const DirLock out_lock("--out", out);
  if (!scenes.empty()) check_output_file("--out", csv_path);
  if (!graph_cases.empty()) check_output_file("--out", graph_path);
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
  if (!scenes.empty()) write_file_atomic(csv_path, csv);
  if (interrupt.interrupted()) {
    std::fprintf(stderr, "loopsim: bench interrupted: %s holds the %zu of %zu scenarios finished\n",
                 scenes.empty() ? "nothing" : csv_path.c_str(), done, scenes.size());
    return 130;
  }
  std::string graph_table;
  if (!graph_cases.empty()) {
    const std::vector<GraphTiming> timings = time_cases(graph_cases, counts, &interrupt);
    if (interrupt.interrupted()) {
      std::fprintf(stderr, "loopsim: bench interrupted in the general path's timings: %s not written\n", graph_path.c_str());
      return 130;
    }
    std::string gcsv = graph_csv_header() + "\n";
    for (const GraphTiming& t : timings) gcsv += graph_csv_row(t) + "\n";
    write_file_atomic(graph_path, gcsv);
    graph_table = graph_timing_table(timings, "scenario");
    report << "## General path (graph mechanisms)\n\n" << graph_cost_note(counts) << "\n" << graph_table << "\n";
  }
  report << "## Operation counts (paper Tables 1 and 2)\n\n" << op_count_report(count_operations(assets));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report << "\nWhole bench: " << secs << " s wall.\n";
  write_file_atomic(report_path, report.str());
  if (!graph_table.empty()) std::printf("%s\n", graph_table.c_str());
  std::printf("bench: %zu scenarios in %.1f s -> %s%s%s%s%s\n", scenes.size() + graph_cases.size(), secs,
              scenes.empty() ? "" : (csv_path + ", ").c_str(), graph_cases.empty() ? "" : (graph_path + ", ").c_str(),
              report_path.c_str(), scenes.empty() ? "" : ", ", scenes.empty() ? "" : (out + "/work_precision_*.png").c_str());
  return 0;
}

}  // namespace loopsim
