// The general path's timings (bench_graph.hpp).
#include "app/bench/bench_graph.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "sim/io/graph_io.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/json_reader.hpp"
#include "sim/model/error.hpp"

namespace loopsim {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double spread(const std::vector<double>& v, double med) {
  if (v.empty() || !(med > 0.0)) return 0.0;
  return (*std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end())) / med;
}

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// Microseconds with three significant figures (at least two decimals below 10).
std::string us(double v) {
  char b[32];
  std::snprintf(b, sizeof b, v < 10 ? "%.2f" : v < 100 ? "%.1f" : "%.0f", v);
  return b;
}

std::string exponent(double t, double t_half, double ratio) {
  if (!(t > 0 && t_half > 0)) return "";
  char b[16];
  std::snprintf(b, sizeof b, "%.2f", std::log(t / t_half) / std::log(ratio));
  return b;
}

// Least-squares slope of log t against log size.
double fitted_exponent(const std::vector<double>& size, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(size.size());
  for (size_t i = 0; i < size.size(); ++i) {
    const double x = std::log(size[i]), y = std::log(t[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// One family's table: the size is the number after the last '-' of each name.
std::string family_table(const std::vector<GraphTiming>& rows, const std::string& size_name, const std::string& what) {
  std::ostringstream o;
  o << "| " << size_name << " | joints | loops | rows | rank | DOF | us/eval | us/step | exponent eval / step (against "
    << size_name << "/2) |\n|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  std::vector<double> size, te, ts;
  auto size_of = [](const GraphTiming& t) { return std::stoi(t.name.substr(t.name.rfind('-') + 1)); };
  for (const GraphTiming& t : rows) {
    const int s = size_of(t);
    std::string growth;
    for (const GraphTiming& h : rows)
      if (s % 2 == 0 && size_of(h) == s / 2)
        growth = exponent(t.us_eval, h.us_eval, 2.0) + " / " + exponent(t.us_step, h.us_step, 2.0);
    o << "| " << s << " | " << t.joints << " | " << t.loops << " | " << t.rows << " | " << t.rank << " | " << t.dof
      << " | " << us(t.us_eval) << " | " << us(t.us_step) << " | " << growth << " |\n";
    size.push_back(s);
    te.push_back(t.us_eval);
    ts.push_back(t.us_step);
  }
  if (size.size() >= 2) {
    char b[200];
    std::snprintf(b, sizeof b, "\nLeast-squares fit over %s = %g..%g: evaluation ~ %s^%.2f, step ~ %s^%.2f.\n",
                  what.c_str(), size.front(), size.back(), size_name.c_str(), fitted_exponent(size, te),
                  size_name.c_str(), fitted_exponent(size, ts));
    o << b;
  }
  return o.str();
}

}  // namespace

void graph_case_efforts(const GraphCase& c, GraphSimulator& sim, std::optional<GraphEfforts>& law,
                        Eigen::VectorXd& tau) {
  if (law)
    tau = law->evaluate(sim);
  else
    tau.noalias() = -c.stiffness.cwiseProduct(sim.q() - c.home);
}

GraphCase graph_scene_case(const std::string& path) {
  const GraphScene s = load_graph_scene(path);
  const GraphMechanism& g = s.mechanism.mechanism;
  GraphSimulator sim(g, s.gravity, s.dt, s.mechanism.home, {}, s.mechanism.home_targets);
  std::vector<std::pair<int, double>> given;
  for (const auto& [name, v] : s.initial_rates)
    for (int j = 0; j < g.coordinates(); ++j)
      if (g.joints[j].name == name) given.emplace_back(j, v);
  sim.set_joint_rates(given);
  GraphCase c(s.name, file_name(s.mechanism_file), std::move(sim), s.gravity);
  c.law.emplace(g, s.law, c.sim.q(), c.sim.data().dof);
  c.max_steps = std::lround(s.duration / s.dt);
  return c;
}

GraphCase graph_mechanism_case(const std::string& path) {
  const GraphFile f = load_graph_file(path);
  GraphSimulator sim(f.mechanism, Eigen::Vector3d::Zero(), 1e-3, f.home, {}, f.home_targets);
  sim.set_independent_rates(Eigen::VectorXd::Constant(sim.data().dof, 0.5));
  GraphCase c(f.mechanism.name, file_name(path), std::move(sim), Eigen::Vector3d::Zero());
  c.stiffness = Eigen::VectorXd::Zero(f.mechanism.coordinates());
  c.home = c.sim.q();
  return c;
}

GraphCase graph_family_case(const std::string& name, const GraphFamilyMember& f, double dt) {
  GraphSimulator sim(f.mechanism, f.gravity, dt, f.home);
  sim.set_independent_rates(Eigen::VectorXd::Constant(sim.data().dof, f.rate));
  GraphCase c(name, f.mechanism.name, std::move(sim), f.gravity);
  c.stiffness = f.stiffness;
  c.home = f.home;
  return c;
}

bool is_mechanism_file(const std::string& path) {
  try {
    const nlohmann::json j = JsonObject::parse_file(path);
    return j.is_object() && !j.contains("mechanism") && (j.contains("bodies") || j.contains("chains"));
  } catch (const InputError&) {
    return false;
  }
}

GraphTiming time_graph_case(const GraphCase& c, const GraphBenchCounts& n) {
  GraphTiming t;
  t.name = c.name;
  t.source = c.source;
  {
    GraphSimulator probe = c.sim;
    const GraphData& d = probe.data();
    t.joints = d.n;
    t.loops = static_cast<int>(probe.mechanism().cuts.size());
    t.rows = d.m;
    t.rank = d.rank;
    t.dof = d.dof;
    t.dt = probe.dt();
  }
  t.steps = static_cast<int>(c.max_steps > 0 ? std::min<long>(n.steps, c.max_steps) : n.steps);
  std::vector<double> step_us, eval_us;
  std::optional<GraphSimulator> end;
  std::optional<GraphEfforts> end_law;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(t.joints);
  for (int r = 0; r < n.repeats; ++r) {
    GraphSimulator sim = c.sim;
    std::optional<GraphEfforts> law = c.law;
    Clock::duration spent{};
    for (int i = 0; i < t.steps; ++i) {
      graph_case_efforts(c, sim, law, tau);
      const Clock::time_point t0 = Clock::now();
      sim.step(tau);
      spent += Clock::now() - t0;
    }
    step_us.push_back(1e6 * std::chrono::duration<double>(spent).count() / t.steps);
    if (r == 0) {
      end.emplace(std::move(sim));
      end_law = std::move(law);
    }
  }
  GraphSimulator& e = *end;
  graph_case_efforts(c, e, end_law, tau);  // those of the next step, at this state
  const Eigen::VectorXd q = e.q(), qd_a = e.qd_a();
  GraphData d = e.data();
  double sink = 0.0;
  for (int r = 0; r < n.repeats; ++r) {
    const Clock::time_point t0 = Clock::now();
    for (int k = 0; k < n.evals; ++k) {
      graph_forward_dynamics(e.mechanism(), d, c.gravity, q, qd_a, tau);
      sink += d.qdd_a[0];
    }
    eval_us.push_back(1e6 * std::chrono::duration<double>(Clock::now() - t0).count() / n.evals);
  }
  if (!std::isfinite(sink)) throw SimulationError("graph mechanism '" + c.name + "': non-finite accelerations");
  t.us_step = median(step_us);
  t.us_eval = median(eval_us);
  t.step_spread = spread(step_us, t.us_step);
  t.eval_spread = spread(eval_us, t.us_eval);
  return t;
}

std::string graph_timing_table(const std::vector<GraphTiming>& rows, const std::string& first) {
  std::ostringstream o;
  o << "| " << first
    << " | mechanism | joints | loops | rows | rank | DOF | dt (s) | us/eval | us/step | spread eval / step |\n"
       "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const GraphTiming& t : rows) {
    char s[64];
    std::snprintf(s, sizeof s, "%.0f%% / %.0f%%", 100 * t.eval_spread, 100 * t.step_spread);
    o << "| " << t.name << " | " << t.source << " | " << t.joints << " | " << t.loops << " | "
      << t.rows << " | " << t.rank << " | " << t.dof << " | " << t.dt << " | " << us(t.us_eval) << " | "
      << us(t.us_step) << " | " << s << " |\n";
  }
  return o.str();
}

std::string graph_scaling_table(const std::vector<GraphTiming>& ladder, const std::vector<GraphTiming>& platform) {
  std::ostringstream o;
  o << "### Ladder of k four-bar loops (four_bar_ladder: 3k joints, k loops, k DOF; gravity, no efforts)\n\n"
    << family_table(ladder, "k", "k")
    << "\n### Platform on N UPS legs (ups_platform: 6N joints, N - 1 loops of 6 rows, 6 DOF; gravity, joint "
       "springs)\n\n"
    << family_table(platform, "N", "N");
  return o.str();
}

std::string graph_cost_note(const GraphBenchCounts& n) {
  std::ostringstream o;
  o << "CPU: " << cpu_model_name() << ", " << std::thread::hardware_concurrency()
    << " logical CPUs, one thread, wall time. Medians of " << n.repeats << " repeats: each repeat steps the mechanism from its "
    << "start state (up to " << n.steps << " steps, at most a scene's duration; rk4 at its dt with the closure "
    << "projection, only the step timed, not the law's efforts), then " << n.evals
    << " forward-dynamics evaluations at the first repeat's end state. spread: (largest - smallest) / median of "
       "the repeats. The general path runs dynamic-size Eigen code built for the build's instruction set; the "
       "chain pack (LOOPSIM_SIMD) does not take part.\n\n"
       "No operation counts: the general path is written for double, not templated on the scalar, so the "
       "counting scalar (sim/math/op_count.hpp) cannot run through it. Its cost is set by the sizes above (n "
       "joints, m closure rows of rank r, f = n - r DOF): one evaluation forms M (n x n, composite rigid bodies), "
       "C (Newton-Euler), A (m x n), G (n x f), I_aa = G^T M G, and factorises A_p (LU, r x r) and I_aa "
       "(Cholesky, f x f) once each; one rk4 step is 4 evaluations, the adaptive partition's check (one LU of "
       "A_p) and the projection's Newton iterations (one LU of A_p each).\n";
  return o.str();
}

std::string graph_csv_header() {
  return "name,mechanism,joints,loops,rows,rank,dof,dt,steps,us_eval,us_step,eval_spread,step_spread";
}

std::string graph_csv_row(const GraphTiming& t) {
  char b[400];
  std::snprintf(b, sizeof b, "%s,%s,%d,%d,%d,%d,%d,%g,%d,%.6g,%.6g,%.3g,%.3g", t.name.c_str(), t.source.c_str(),
                t.joints, t.loops, t.rows, t.rank, t.dof, t.dt, t.steps, t.us_eval, t.us_step,
                t.eval_spread, t.step_spread);
  return b;
}

std::string cpu_model_name() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) {
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(" \t"));
        if (!v.empty()) return v;
      }
    }
  return "unknown CPU";
}

}  // namespace loopsim
