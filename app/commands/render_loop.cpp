// The frame loop of `loopsim render` (render_loop.hpp).
#include "app/commands/render_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "sim/algorithm/graph_kinematics.hpp"
#include "sim/io/output_file.hpp"
#include "sim/model/error.hpp"

namespace loopsim::render_command {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Progress::Progress(long total)
    : total_(total), on_(::isatty(STDERR_FILENO) == 1), t0_(std::chrono::steady_clock::now()) {}

void Progress::update(long done) {
  if (!on_) return;
  const double t = seconds_since(t0_);
  if (done < total_ && t - last_ < 0.2) return;
  last_ = t;
  const int width = 30;
  const int fill = static_cast<int>(width * done / std::max(1L, total_));
  const double fps = done / std::max(t, 1e-9);
  const double eta = fps > 0 ? (total_ - done) / fps : 0.0;
  std::fprintf(stderr, "\r[%.*s%*s] %ld/%ld frames  %.1f fps  %.0f s left ", fill,
               "##############################", width - fill, "", done, total_, fps, eta);
  std::fflush(stderr);
}

void Progress::clear() {
  if (on_) std::fprintf(stderr, "\r\033[K");
}

void FrameStages::close_writers() {
  try {
    writer.finish();
    if (video) video->finish();
  } catch (const std::runtime_error&) {
  }
}

void FrameStages::report_stop(const std::string& what) {
  progress.clear();
  std::fprintf(stderr, "loopsim: render stopped: %s; the frames before it are complete on disk\n", what.c_str());
}

bool FrameLoop::run(long n_frames, double fps, double dt) {
  try {
    draw_frames(n_frames, fps, dt);
  } catch (const SimulationError&) {
    progress.clear();
    csv.flush();
    print_warnings(sim);  // the warnings of the steps before the stop
    close_writers();
    throw;
  } catch (const std::runtime_error& e) {  // a frame or a CSV row could not be written (disk full, ffmpeg gone)
    std::string what = e.what();
    try {
      csv.flush();
    } catch (const WriteError& w) {
      what += std::string("; ") + w.what();
    }
    report_stop(what);
    return false;
  }
  return true;
}

bool FrameLoop::finish() {
  try {
    csv.close();
    writer.finish();
    if (video) video->finish();
  } catch (const std::runtime_error& e) {
    progress.clear();
    std::fprintf(stderr, "loopsim: render stopped: %s; the frames before it are complete on disk\n", e.what());
    return false;
  }
  return true;
}

void FrameLoop::draw_frames(long n_frames, double fps, double dt) {
  for (long k = 0; k < n_frames && !g_interrupted; ++k) {
    // simulate up to the step nearest to t_k = k / fps
    if (!simulate_to(frame_step(k, fps, dt))) break;
    draw(k, n_frames);
    ++frames;
    progress.update(frames);
  }
}

bool FrameLoop::simulate_to(long target) {
  const auto t0 = std::chrono::steady_clock::now();
  // the plots and the comparison's extremes see every step (both worlds
  // where they meet), not only the frame instants; nothing is observed
  // between frames when neither asks for it
  // the steps' CPU time, as `loopsim simulate` counts it: the thread's own
  // (the writer and llvmpipe threads that share the cores add nothing), less
  // what it spent on the ODE world and the samples in between
  const double cpu0 = thread_seconds();
  double between = 0;
  while (sim.steps() < target && !g_interrupted) {
    sim.step();
    if (!ode && !every_step) continue;
    const auto tb = std::chrono::steady_clock::now();
    if (ode) ode->follow();
    if (every_step && sim.steps() < target && (!ode || ode->aligned())) {
      sim.observe(snap);
      if (ode) ode->world().observe(ode_snap);
      stats.record(snap, ode ? &ode_snap : nullptr);
      history.record(snap, ode ? &ode_snap : nullptr);
    }
    between += seconds_since(tb);
  }
  t_step += std::max(0.0, thread_seconds() - cpu0 - between);
  if (g_interrupted) return false;
  sim.observe(snap);
  if (ode) ode->world().observe(ode_snap);
  stats.record(snap, ode ? &ode_snap : nullptr);
  csv.write(snap, ode ? &ode_snap : nullptr);
  history.record(snap, ode ? &ode_snap : nullptr);
  t_sim += seconds_since(t0);
  return true;
}

void FrameLoop::draw(long k, long n_frames) {
  auto t0 = std::chrono::steady_clock::now();
  char more[120];
  int len = std::snprintf(more, sizeof more, "   frame %ld/%ld", k, n_frames - 1);
  if (ode && len > 0 && len < int(sizeof more))
    std::snprintf(more + len, sizeof more - len, "   ODE: %.0f ns/step, deviation %.2e m",
                  1e9 * ode->ode_seconds() / std::max(1L, ode->ode_steps()), stats.last.pos);
  ov.status =
      render::status_text(snap.t, sim.scene().solver, sim.steps() > 0 ? 1e9 * t_step / sim.steps() : 0.0) + more;
  renderer.draw(snap, opt.overlay ? &ov : nullptr, ode ? &ode_snap : nullptr);
  t_draw += seconds_since(t0);
  hand_off(k);
}

void FrameStages::hand_off(long k) {
  if (read_back) {
    auto t0 = std::chrono::steady_clock::now();
    std::shared_ptr<render::Frame> f = pool.acquire(opt.width, opt.height);
    f->index = k;
    f->fxaa = renderer.post_fxaa();
    f->keep = renderer.overlay_panels();
    renderer.read_pixels(f->rgba.data());  // straight into the buffer the writers consume
    t_read += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    writer.push(std::move(f));
    t_wait += seconds_since(t0);
  }
}

GraphFrameLoop::GraphFrameLoop(GraphSimulator& sim, GraphEfforts& law, render::FrameRenderer& renderer,
                               GraphCsv& csv, render::FramePool& pool, render::FrameWriter& writer,
                               Progress& progress, const render::FrameOptions& opt, bool pngs,
                               render::VideoPipe* video)
    : FrameStages(renderer, pool, writer, progress, opt, pngs, video), sim(sim), law(law), csv(csv),
      efforts_(law.kind() != GraphLaw::Kind::None), tau_(law.evaluate(sim)), q_before_(sim.q()),
      pose_(make_graph_data(sim.mechanism())) {}

bool GraphFrameLoop::run(long n_frames, double fps) {
  try {
    draw_frames(n_frames, fps);
  } catch (const SimulationError&) {
    progress.clear();
    csv.flush();
    close_writers();
    throw;
  } catch (const std::runtime_error& e) {
    std::string what = e.what();
    try {
      csv.flush();
    } catch (const WriteError& w) {
      what += std::string("; ") + w.what();
    }
    report_stop(what);
    return false;
  }
  return true;
}

bool GraphFrameLoop::finish() {
  try {
    csv.close();
    writer.finish();
    if (video) video->finish();
  } catch (const std::runtime_error& e) {
    report_stop(e.what());
    return false;
  }
  return true;
}

void GraphFrameLoop::draw_frames(long n_frames, double fps) {
  const double dt = sim.dt();
  for (long k = 0; k < n_frames && !g_interrupted; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const long target = frame_step(k, fps, dt);
    const double cpu0 = thread_seconds();
    while (sim.steps() < target && !g_interrupted) {
      if (efforts_) q_before_ = sim.q();
      sim.step(tau_);
      ranges.after_step(sim);
      if (efforts_) {
        work += tau_.dot(sim.q() - q_before_);  // held efforts: exact over the step
        tau_ = law.evaluate(sim);
      }
    }
    t_step += thread_seconds() - cpu0;
    if (g_interrupted) break;
    const GraphSimulator::Observation o = sim.observe();
    if (k == 0) e0 = o.energy;
    energy = o.energy;
    closure_max = std::max(closure_max, o.closure);
    kinetic_max = std::max(kinetic_max, o.kinetic);
    csv.row(sim.time(), sim.q(), o.qd, tau_, o.energy, work, o.closure);
    t_sim += seconds_since(t0);
    draw(k, n_frames);
    ++frames;
    progress.update(frames);
  }
}

void GraphFrameLoop::draw(long k, long n_frames) {
  const auto t0 = std::chrono::steady_clock::now();
  char more[40];
  std::snprintf(more, sizeof more, "   frame %ld/%ld", k, n_frames - 1);
  ov.status = render::graph_status_text(sim.time(), sim.rk45(), sim.dt(),
                                        sim.steps() > 0 ? 1e9 * t_step / sim.steps() : 0.0) + more;
  renderer.graph_view().build(sim.q(), pose_, items_);
  renderer.draw_items(items_, opt.overlay ? &ov : nullptr);
  t_draw += seconds_since(t0);
  hand_off(k);
}

namespace {

// The summary line of either loop; `what` (after the stage times) is the
// comparison's or the energy balance's part, starting with "; ".
void print_summary_line(const std::string& name, const RenderFlags& f, const FrameStages& loop, long steps,
                        const render::FrameWriter::Times& wt, double wall, double cpu_all, double cpu_main,
                        double t_finish, double t_prepass, bool video, const std::string& what) {
  const long frames = loop.frames;
  const std::string& out = f.out;
  const render::FrameOptions& opt = f.opt;
  const double per = 1e3 / std::max(1L, frames);
  std::string where = out + "/trajectory.csv";
  if (!f.no_png && frames > 0)
    where = out + "/frame_00000.png .. " + render::FrameWriter::file_name(frames - 1) + ", " + where;
  if (video) where += ", " + f.video;
  std::string prepass;  // before the frames, not in their time
  if (t_prepass > 0) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "; camera framed by a %.2f s pre-pass", t_prepass);
    prepass = buf;
  }
  // main-thread stages are wall time (the critical path); writer stages CPU
  // time; llvmpipe's rasteriser threads get what the process used besides
  std::printf(
      "render %s: %s%ld frames %dx%d (%s%s) in %.2f s = %.1f fps; per frame: main thread sim %.1f ms (%.0f ns/step), "
      "draw %.1f ms, "
      "read-back %.1f ms, writer wait %.1f ms; CPU %.1f ms in all: main %.1f, llvmpipe %.1f, FXAA %.1f, PNG %.1f, "
      "files %.1f (%d writer threads)%s%s -> %s\n",
      name.c_str(), g_interrupted ? "interrupted after " : "", frames, opt.width, opt.height,
      render::antialias_name(opt.antialias), opt.overlay ? ", overlay" : "", wall, frames / std::max(wall, 1e-9),
      loop.t_sim * per, 1e9 * loop.t_step / std::max(1L, steps), loop.t_draw * per, loop.t_read * per,
      (loop.t_wait + t_finish) * per, cpu_all * per, cpu_main * per,
      (cpu_all - cpu_main - wt.finish - wt.encode - wt.write) * per, wt.finish * per, wt.encode * per, wt.write * per,
      f.threads, prepass.c_str(), what.c_str(), where.c_str());
}

}  // namespace

void print_summary(const Scene& sc, const RenderFlags& f, const FrameLoop& loop, const render::FrameWriter::Times& wt,
                   double wall, double cpu_all, double cpu_main, double t_finish, double t_prepass, bool video) {
  const OdeComparison* ode = loop.ode;
  const ComparisonStats& stats = loop.stats;
  std::string compare;
  if (ode) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "; ODE world: %.0f ns/step (minimal %.0f ns/step), deviation final %.2e m %.2e rad, largest %.2e m "
                  "%.2e rad, largest closure minimal %.2e m ode %.2e m",
                  1e9 * ode->ode_seconds() / std::max(1L, ode->ode_steps()),
                  1e9 * loop.t_step / std::max(1L, loop.sim.steps()),
                  stats.last.pos, stats.last.rot, stats.largest.pos, stats.largest.rot, stats.closure_max,
                  stats.ode_closure_max);
    compare = buf;
  }
  print_summary_line(sc.name, f, loop, loop.sim.steps(), wt, wall, cpu_all, cpu_main, t_finish, t_prepass, video,
                     compare);
}

void print_summary(const std::string& name, const RenderFlags& f, const GraphFrameLoop& loop,
                   const render::FrameWriter::Times& wt, double wall, double cpu_all, double cpu_main, double t_finish,
                   double t_prepass, bool video) {
  const GraphMechanism& g = loop.sim.mechanism();
  const double balance = loop.energy - loop.e0 - loop.work;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "; general path (graph: %d joints, %zu loop%s, %d DOF) pcdm on every loop, %s dt=%g projection=on, largest closure "
                "%.2e, energy change %.6g J (work %.6g J, balance error %.3g J, %.3g of the largest kinetic energy), "
                "partition switches %ld",
                g.coordinates(), g.cuts.size(), g.cuts.size() == 1 ? "" : "s", loop.sim.data().dof,
                loop.sim.rk45() ? "rk45" : "rk4", loop.sim.dt(),
                loop.closure_max, loop.energy - loop.e0, loop.work, balance,
                loop.kinetic_max > 0 ? std::abs(balance) / loop.kinetic_max : 0.0, loop.sim.partition_switches());
  print_summary_line(name, f, loop, loop.sim.steps(), wt, wall, cpu_all, cpu_main, t_finish, t_prepass, video, buf);
}

}  // namespace loopsim::render_command
