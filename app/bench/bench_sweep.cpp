// The work-precision sweep (bench_sweep.hpp).
#include "app/bench/bench_sweep.hpp"

#include <algorithm>
#include <atomic>
#include <functional>
#include <iterator>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <system_error>
#include <tuple>

#include "app/cli.hpp"
#include "app/interrupt.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/ode_world.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim {
namespace {

using Clock = std::chrono::steady_clock;
using Positions = std::vector<Eigen::Vector3d>;

const Method kSweepMethods[] = {Method::Pcdm, Method::Hocm, Method::Ictm};
const Integrator kSweepIntegrators[] = {Integrator::Euler, Integrator::SymplecticEuler, Integrator::Rk4};
// Second and third order (heun, bs3), ictm only, projection on and off at every
// dt: the methods give the same trajectory to round-off, so their cost with
// hocm or pcdm scales as the fixed-step runs of the other integrators show.
const Integrator kLowOrder[] = {Integrator::Heun, Integrator::Bs3};
int integrator_rank(const std::string& name) {
  for (int i = 0; i < static_cast<int>(std::size(kIntegrators)); ++i)
    if (name == kIntegrators[i].name) return i;
  return static_cast<int>(std::size(kIntegrators));
}

bool actuated(const Scene& s) { return s.actuator.kp != 0.0 || s.actuator.kd != 0.0; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Observes a snapshot at a sample instant: error against the reference,
// closure, energy balance; returns false when the run has to stop.
struct Tracker {
  const Positions* ref = nullptr;
  Positions x;
  double e0 = 0;
  BenchRow* row = nullptr;
  bool first = true;
  bool sample(const Snapshot& s) {
    const Eigen::Vector3d p = s.bodies[0].x;
    if (!p.allFinite() || !std::isfinite(s.energy) || !std::isfinite(s.closure_pos)) {
      row->status = "nan";
      return false;
    }
    if (first) { e0 = s.energy; first = false; }
    x.push_back(p);
    row->closure_max = std::max(row->closure_max, s.closure_pos);
    row->energy_err = std::max(row->energy_err, std::abs(s.energy - e0 - s.work));
    if (ref && x.size() <= ref->size()) {
      const double e = (p - (*ref)[x.size() - 1]).norm();
      row->err_pos_max = std::max(row->err_pos_max, e);
      row->err_pos_final = e;
      if (e > 1.0) {  // a metre off on mechanisms of about half a metre
        row->status = "diverged";
        row->note = "platform more than 1 m from the reference";
        return false;
      }
    }
    if (s.closure_pos > 0.1) {
      row->status = "diverged";
      row->note = "loop closure gap above 0.1 m";
      return false;
    }
    return true;
  }
};

// The status of a run that stopped, from the SimulationError message of
// simulator.hpp (the checks that stop a run each name themselves first).
void stopped(BenchRow& row, const std::exception& e) {
  const std::string what = e.what();
  auto has = [&](const char* s) { return what.find(s) != std::string::npos; };
  if (has("energy defect:")) row.status = "defect";
  else if (has("left its range")) row.status = "limit";
  else if (has("rk45 cannot meet")) row.status = "tol";
  else {
    row.status = has("singular") ? "singular" : "diverged";
    if (has("NaN") || has("nan")) row.status = "nan";
  }
  row.note = what;
  char tol[32] = "";
  if (row.tol > 0) std::snprintf(tol, sizeof tol, " tol=%g", row.tol);
  std::fprintf(stderr, "bench %s: %s %s proj %s dt=%g%s stopped (%s): %s\n", row.scenario.c_str(),
               row.method.c_str(), row.integrator.c_str(), row.projection.c_str(), row.dt, tol, row.status.c_str(),
               what.c_str());
}

// What the stepper counted over the tracked run (also when it stopped).
void record(BenchRow& row, Simulation& w) {
  row.defect_worst = w.defect_worst();
  row.rk45_steps = w.rk45_steps();
  row.rk45_rejected = w.rk45_rejected();
}
void record(BenchRow&, OdeWorld&) {}

void finish(BenchRow& row, const Tracker& t, long expected_samples) {
  if (row.status == "ok" && long(t.x.size()) < expected_samples) row.status = "diverged";
  // A run that stopped keeps the largest error it had reached; it has no final error.
  if (row.status != "ok") row.err_pos_final = std::numeric_limits<double>::infinity();
}

void label(BenchRow& row, const Scene& base, const char* engine, const char* method, const char* integrator,
           const char* projection, double dt) {
  row.scenario = base.name;
  row.engine = engine;
  row.method = method;
  row.integrator = integrator;
  row.projection = projection;
  row.dt = dt;
}

// Up to n timed calls of step(), sample() after every `every`-th (0: never)
// until it returns false; ns per step, 0 when none ran.
template <class Step, class Sample>
double timed_steps(long n, long every, Step&& step, Sample&& sample) {
  double secs = 0;
  long done = 0;
  bool go = true;
  for (long i = 1; i <= n && go && !g_interrupted; ++i) {
    const auto t0 = Clock::now();
    step();
    secs += std::chrono::duration<double>(Clock::now() - t0).count();
    ++done;
    if (every > 0 && i % every == 0) go = sample();
  }
  return done > 0 ? 1e9 * secs / done : 0.0;
}

// The tracked run (sampled against the reference) and `repeats - 1` timing
// repeats over the first repeat_window, each on a fresh stepper from make()
// (anything with step() and observe(Snapshot&)); fills row's cost, errors and
// status and returns the positions at the sample instants.
template <class Make>
Positions measure(const BenchConfig& c, double dt, const Positions* ref, int repeats, BenchRow& row, Make&& make) {
  Tracker t;
  t.ref = ref;
  t.row = &row;
  const long n = std::lround(c.duration / dt), every = std::max(1L, std::lround(c.sample_dt / dt));
  const long nw = std::min(n, std::max(1L, std::lround(c.repeat_window / dt)));
  std::vector<double> ns;
  for (int k = 0; k < std::max(1, repeats) && row.status == "ok"; ++k) {
    decltype(make()) w;
    try {
      w = make();
      Snapshot snap;
      const bool track = k == 0;
      if (track) {
        w->observe(snap);
        if (!t.sample(snap)) break;
      }
      const double v = timed_steps(track ? n : nw, track ? every : 0, [&] { w->step(); }, [&] {
        w->observe(snap);
        return t.sample(snap);
      });
      if (v > 0) ns.push_back(v);
      if (track) record(row, *w);
    } catch (const std::exception& e) {
      if (k == 0) {
        stopped(row, e);
        if (w) record(row, *w);
      }
      break;
    }
  }
  row.ns_per_step = median(ns);
  row.cost_per_sim_s = row.ns_per_step * 1e-9 / dt;
  finish(row, t, n / every + 1);
  return t.x;
}

// The energy-defect check of every step (solver.on_defect) stays at the
// scenes' default, stop, not warn: at the bench's settings no run trips it.
// Measured with `loopsim simulate` (ictm, whole scene): the worst relative
// defect of a step is explicit Euler's at dt = 1e-2 s on shoulder-coast,
// 7.0e-3 with projection (1.2e-3 without) against the limit 1e-2; at 1 ms
// the first-order schemes reach 2.3e-3 (stewart-track), 8e-5 (stewart-sway),
// 1e-5 (shoulder-track); rk4 at most 2.2e-6 (shoulder-coast at 1e-2 s). So
// "warn" would measure the same runs, while "stop" keeps the bench honest: a
// run whose step misses its energy balance is listed as "defect" instead of
// being measured as if it were right. defect_worst records every run's worst
// step either way.
constexpr Policy kBenchOnDefect = Policy::Stop;

// One minimal-coordinate run (tol: rk45's tolerance, unused by the others);
// the positions at the sample instants.
Positions run_minimal(const Scene& base, Method m, Integrator in, bool proj, double dt, const BenchConfig& c,
                      const Positions* ref, int repeats, BenchRow& row, double tol = 0) {
  Scene s = base;
  s.solver.method = m;
  s.solver.integrator = in;
  s.solver.projection = proj;
  s.solver.dt = dt;
  s.solver.on_defect = kBenchOnDefect;
  if (in == Integrator::Rk45) s.solver.tol = tol;
  s.duration = c.duration;
  label(row, base, "loopsim", method_name(m), integrator_name(in), proj ? "on" : "off", dt);
  if (in == Integrator::Rk45) row.tol = tol;
  return measure(c, dt, ref, repeats, row, [&] { return make_simulation(s, cli::simd_from_environment()); });
}

void run_ode(const Scene& base, OdeStepper stepper, double dt, const BenchConfig& c, const Positions* ref,
             int repeats, BenchRow& row) {
  Scene s = base;
  s.solver.dt = dt;
  s.duration = c.duration;
  s.ode.stepper = stepper;
  s.ode.dt = dt;
  const bool world = stepper == OdeStepper::World;
  label(row, base, "ode", world ? "dWorldStep" : "dWorldQuickStep", world ? "ode-world" : "ode-quick", "-", dt);
  // the ODE world starts from the minimal model's assembled state
  Snapshot start;
  Scene assembled;
  try {
    std::unique_ptr<Simulation> sim = make_simulation(s, cli::simd_from_environment());
    sim->observe(start);
    assembled = sim->scene();
  } catch (const std::exception& e) {
    stopped(row, e);
    finish(row, Tracker{}, 1);
    return;
  }
  measure(c, dt, ref, repeats, row, [&] { return std::make_unique<OdeWorld>(assembled, start); });
}

}  // namespace

BenchConfig bench_config(const Scene& s, bool quick) {
  BenchConfig c;
  const bool act = actuated(s);
  if (quick) {
    c.dts = act ? std::vector<double>{1e-3, 5e-4, 2.5e-4} : std::vector<double>{1e-2, 5e-3, 1e-3};
    c.rk45_dts = {act ? 1e-3 : 1e-2};
    c.rk45_tols = {1e-6, 1e-12};
    // shoulder-coast 1 s: it starts from rest and speeds up, so rk45's tolerance
    // only bites (more steps, a smaller error) after the first few tenths
    c.duration = std::min(s.duration, act ? 0.2 : 1.0);
    c.ref_dt = 2.5e-5;
    c.repeats = 1;
    c.repeat_window = 0;
  } else {
    // divisors of the 1 ms control period, about a factor 2 apart; with the
    // reference this is ~7 min on two idle cores (the smallest steps of pcdm
    // and rk4 are most of it)
    c.dts = {1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5};
    if (!act) c.dts.insert(c.dts.begin(), {1e-2, 5e-3, 2e-3});
    // rk45: dt is its output grid, the 1 ms control period (unactuated: also
    // 1e-2 s, nothing holds it to the control grid); its own steps are
    // adaptive inside. ictm only: the three methods give the same trajectory
    // to round-off, so rk45 takes the same steps with each and its cost scales
    // as the fixed-step runs show (hocm ~2.7x, pcdm ~6x ictm per evaluation).
    c.rk45_dts = {1e-3};
    if (!act) c.rk45_dts.insert(c.rk45_dts.begin(), 1e-2);
    c.rk45_tols = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
    c.duration = s.duration;
    // rk4 at 1.25e-5 s differs from 2.5e-5 s by ~1e-13 m (the halving check in
    // report.md), three orders below the 1e-10 m asked for
    c.ref_dt = 1.25e-5;
    c.repeats = 3;
    c.repeat_window = std::min(s.duration, 0.1);
  }
  c.sample_dt = *std::max_element(c.dts.begin(), c.dts.end());  // every dt divides it
  return c;
}

namespace {

// Runs tasks on `jobs` threads (each task single-threaded); `main_only` run on
// the calling thread first (the ODE library is used from the main thread only).
// After an interrupt no task starts. A thread that cannot be started is
// std::system_error, once the threads already started are joined.
void run_tasks(std::vector<std::function<void()>>& tasks, std::vector<std::function<void()>>& main_only, int jobs) {
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; !g_interrupted && (i = next.fetch_add(1)) < tasks.size();) tasks[i]();
  };
  std::vector<std::thread> pool;
  try {
    for (int k = 1; k < jobs; ++k) pool.emplace_back(worker);
  } catch (const std::system_error& e) {
    next = tasks.size();
    for (auto& t : pool) t.join();
    throw std::system_error(e.code(), "cannot start thread " + std::to_string(pool.size() + 1) + " of " +
                                          std::to_string(jobs));
  }
  for (auto& t : main_only) t();
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace

ScenarioResult run_scenario_bench(const Scene& s, const BenchConfig& c) {
  ScenarioResult out;
  ReferenceInfo& ref = out.ref;
  ref.scenario = s.name;
  ref.dt = c.ref_dt;
  ref.dt_check = 2 * c.ref_dt;
  ref.duration = c.duration;
  ref.sample_dt = c.sample_dt;
  ref.defect_max = s.solver.defect_max;
  const auto t0 = Clock::now();
  BenchRow r1, r2;
  Positions coarse, fine;
  {
    std::vector<std::function<void()>> tasks, none;
    tasks.push_back([&] { coarse = run_minimal(s, Method::Ictm, Integrator::Rk4, true, ref.dt_check, c, nullptr, 1, r1); });
    tasks.push_back([&] { fine = run_minimal(s, Method::Ictm, Integrator::Rk4, true, ref.dt, c, nullptr, 1, r2); });
    run_tasks(tasks, none, c.jobs);
  }
  ref.halving_diff = 0;
  for (size_t i = 0; i < coarse.size() && i < fine.size(); ++i)
    ref.halving_diff = std::max(ref.halving_diff, (coarse[i] - fine[i]).norm());
  if (r1.status != "ok" || r2.status != "ok" || coarse.size() != fine.size())
    ref.halving_diff = std::numeric_limits<double>::infinity();
  ref.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::fprintf(stderr, "bench %s: reference rk4 dt=%g (halving check from %g: %.2e m) in %.1f s\n", s.name.c_str(),
               ref.dt, ref.dt_check, ref.halving_diff, ref.seconds);
  const size_t n_rk45 = 2 * c.rk45_dts.size() * c.rk45_tols.size();
  const size_t n_min = (18 + 2 * std::size(kLowOrder)) * c.dts.size() + n_rk45;
  out.rows.resize(n_min + 2 * c.dts.size());
  std::vector<std::function<void()>> tasks, ode_tasks;
  size_t k = 0;
  // rk45 (ictm, see bench_config), tightest tolerance first
  for (auto tol_it = c.rk45_tols.rbegin(); tol_it != c.rk45_tols.rend(); ++tol_it)
    for (double dt : c.rk45_dts)
      for (bool proj : {true, false}) {
        const double tol = *tol_it;
        BenchRow* row = &out.rows[k++];
        tasks.push_back([&, proj, dt, tol, row] {
          run_minimal(s, Method::Ictm, Integrator::Rk45, proj, dt, c, &fine, c.repeats, *row, tol);
        });
      }
  // the most expensive (smallest dt, rk4, pcdm) first, so the threads finish together
  for (auto dt_it = c.dts.rbegin(); dt_it != c.dts.rend(); ++dt_it)
    for (Method m : kSweepMethods)
      for (Integrator in : kSweepIntegrators)
        for (bool proj : {true, false}) {
          const double dt = *dt_it;
          BenchRow* row = &out.rows[k++];
          tasks.push_back([&, m, in, proj, dt, row] { run_minimal(s, m, in, proj, dt, c, &fine, c.repeats, *row); });
        }
  for (auto dt_it = c.dts.rbegin(); dt_it != c.dts.rend(); ++dt_it)
    for (Integrator in : kLowOrder)
      for (bool proj : {true, false}) {
        const double dt = *dt_it;
        BenchRow* row = &out.rows[k++];
        tasks.push_back([&, in, proj, dt, row] { run_minimal(s, Method::Ictm, in, proj, dt, c, &fine, c.repeats, *row); });
      }
  for (OdeStepper st : {OdeStepper::World, OdeStepper::Quick})
    for (double dt : c.dts) {
      BenchRow* row = &out.rows[k++];
      ode_tasks.push_back([&, st, dt, row] { run_ode(s, st, dt, c, &fine, c.repeats, *row); });
    }
  run_tasks(tasks, ode_tasks, c.jobs);
  // rows in a fixed order: method, integrator, projection, dt descending, tol descending; then ODE
  std::stable_sort(out.rows.begin(), out.rows.begin() + n_min, [](const BenchRow& a, const BenchRow& b) {
    auto key = [](const BenchRow& r) {
      const int m = r.method == "pcdm" ? 0 : r.method == "hocm" ? 1 : 2;
      const int i = integrator_rank(r.integrator);
      return std::make_tuple(m, i, r.projection == "on" ? 0 : 1, -r.dt, -r.tol);
    };
    return key(a) < key(b);
  });
  std::fprintf(stderr, "bench %s: %zu runs in %.1f s\n", s.name.c_str(), out.rows.size(),
               std::chrono::duration<double>(Clock::now() - t0).count());
  return out;
}

}  // namespace loopsim
