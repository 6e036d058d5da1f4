// loopsim render SCENE --out DIR [options]: simulate a scene and write its
// frames (PNG sequence and/or an MP4 through ffmpeg) and its trajectory CSV.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "app/trajectory_csv.hpp"
#include "render/backends/frame_renderer.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/video.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/io/output_file.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
namespace {

const std::string kHelp =
    "usage: loopsim render SCENE --out DIR [options]\n"
    "\n"
    "Simulates SCENE and draws a frame every 1/fps of simulated time (independent\n"
    "of the integration step) off-screen with OSMesa: DIR/frame_00000.png, ...,\n"
    "DIR/trajectory.csv (the simulate format, one row per frame) and optionally a\n"
    "video. Camera and overlay plots come from the scene's \"render\" section.\n"
    "\n"
    "options:\n"
    "  --out DIR                 output directory (created if missing)\n"
    "  --size WxH                frame size in pixels (default 1280x720)\n"
    "  --fps N                   frames per second of simulated time (default 60)\n"
    "  --duration SECONDS        simulated time (default: the scene's)\n"
    "  --method " + name_list(kMethods, "|") + "   --integrator " + name_list(kIntegrators, "|") + "\n"
    "  --dt SECONDS   --tol X (rk45)   --on-defect " + name_list(kPolicies, "|") + "\n"
    "  --projection on|off   --independent adaptive|actuated   as for simulate\n"
    "  --camera AZ,EL,DIST[,TX,TY,TZ]  orbit camera: azimuth and elevation in degrees, distance\n"
    "                            and target in m (default: the whole motion framed beside the plots)\n"
    "  --aa fxaa|msaa4|none      anti-aliasing (default fxaa; msaa4 is ~3x slower here)\n"
    "  --video FILE.mp4          also pipe the frames into ffmpeg (H.264, yuv420p)\n"
    "  --no-png                  write no PNG files (with --video: the video only)\n"
    "  --png fast|small          PNG compression: fast (default; ~3 ms per 720p frame) or small\n"
    "                            (libdeflate, ~7 ms, files ~2/3 the size)\n"
    "  --no-overlay              no plots, status line or joint key\n"
    "  --threads N               PNG encoding threads (default: the number of cores)\n"
    "\n"
    "With --compare-ode the ODE world is drawn as a violet translucent ghost over the\n"
    "mechanism, the closure and energy plots show both worlds, a deviation plot is\n"
    "added (bottom right) unless the scene has one, and trajectory.csv gets the\n"
    "ode.* columns of simulate --compare-ode. The ODE step must divide the time of\n"
    "every frame (an ODE step that divides --dt always does).\n"
    "\n"
    "A progress bar is shown on stderr when it is a terminal. Ctrl-C stops cleanly:\n"
    "every frame written so far is complete, in order, and the video is closed.\n"
    "Exit codes: 0 done, 1 writing failed (disk full, ffmpeg stopped), 2 bad input,\n"
    "3 simulation failed, 130 interrupted.\n"
    "\n";

using cli::parse_camera;  // finite values in range (cli.cpp)
using cli::parse_size;

double cpu_seconds(clockid_t clock) {
  timespec t;
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Progress {
 public:
  explicit Progress(long total) : total_(total), on_(::isatty(STDERR_FILENO) == 1), t0_(std::chrono::steady_clock::now()) {}
  void update(long done) {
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
  void clear() {
    if (on_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  long total_;
  bool on_;
  std::chrono::steady_clock::time_point t0_;
  double last_ = -1.0;
};

// Frame k shows the minimal model's step nearest to k / fps; with the ODE
// world that instant must be an ODE step too.
long frame_step(long k, double fps, double dt) { return std::lround(static_cast<double>(k) / fps / dt); }

void check_frame_instants(const Scene& s, double fps, const std::string& what) {
  const double dt = s.solver.dt, dt_ode = ode_step(s, what);
  const long n_frames = static_cast<long>(std::floor(s.duration * fps + 1e-9)) + 1;
  for (long k = 0; k < n_frames; ++k) {
    const double n = static_cast<double>(frame_step(k, fps, dt)) * dt / dt_ode;
    if (std::abs(n - std::round(n)) > 1e-9 * std::max(1.0, n)) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    ": the ODE time step %g s does not divide the time of frame %ld (t = %g s); use an ODE step "
                    "that divides dt = %g s",
                    dt_ode, k, static_cast<double>(frame_step(k, fps, dt)) * dt, dt);
      throw InputError(what + buf);
    }
  }
}

// The box the mechanism fills over the whole motion, for the default camera
// (in the axes of `basis`: render::view_basis):
// a second simulation of the scene run ahead of the frames, looked at on at
// most 400 frame instants, stopped early by a failure (the real run reports
// it) or after 3 s of wall time (a long scene: the box of its first part).
Eigen::AlignedBox3d motion_bounds(const Scene& scene, const render::MechanismView& view, double fps, long n_frames,
                                  const Eigen::Matrix3d& basis) {
  Eigen::AlignedBox3d box;
  std::vector<render::DrawItem> items;
  Snapshot s;
  try {
    std::unique_ptr<Simulation> sim = make_simulation(scene, cli::simd_from_environment());
    const auto t0 = std::chrono::steady_clock::now();
    const long stride = std::max(1L, n_frames / 400);
    for (long k = 0; k < n_frames && !g_interrupted; k += stride) {
      const long target = frame_step(k, fps, scene.solver.dt);
      while (sim->steps() < target) sim->step();
      sim->observe(s);
      view.build(s, items);
      render::extend_bounds(view, items, box, basis);
      if (seconds_since(t0) > 3.0) break;
    }
  } catch (const SimulationError&) {
  }
  return box;
}

// Whatever holds a frame's name in `dir` must be a file that may be replaced.
void check_frame_files(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 10 && name.compare(0, 6, "frame_") == 0 && name.compare(name.size() - 4, 4, ".png") == 0)
      check_replaceable("--out", e.path().string());
  }
}

}  // namespace

int cmd_render(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs(kHelp.c_str(), stdout);
    std::fputs(cli::kOdeHelp, stdout);
    return 0;
  }
  std::string out, v, video;
  render::FrameOptions opt;
  double fps = 60.0;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CameraSettings camera_flag;
  bool camera_given = false;
  args.value("--out", out);
  if (args.value("--size", v)) parse_size(v, opt.width, opt.height);
  if (args.value("--fps", v)) {
    fps = cli::parse_double("--fps", v);
    if (!(fps > 0.0 && fps <= 1000.0)) throw InputError("--fps: must lie in (0, 1000], got '" + v + "'");
  }
  if (args.value("--camera", v)) {
    parse_camera(v, camera_flag);
    camera_given = true;
  }
  if (args.value("--aa", v) && !render::parse_antialias(v, opt.antialias))
    throw InputError("--aa: unknown anti-aliasing '" + v + "' (fxaa, msaa4, none)");
  args.value("--video", video);
  const bool no_png = args.flag("--no-png");
  render::PngCompression png = render::PngCompression::Fast;
  if (args.value("--png", v)) {
    if (v == "small") png = render::PngCompression::Small;
    else if (v != "fast") throw InputError("--png: unknown compression '" + v + "' (fast, small)");
  }
  opt.overlay = !args.flag("--no-overlay");
  if (args.value("--threads", v)) {
    threads = static_cast<int>(cli::parse_long("--threads", v));
    if (threads < 1 || threads > 64) throw InputError("--threads: must lie in 1..64, got '" + v + "'");
  }
  const cli::SolverFlags flags = cli::read_solver_flags(args);
  const cli::OdeCliFlags ode_flags = cli::read_ode_flags(args);
  const std::vector<std::string> pos = args.positional();
  if (pos.size() != 1) throw InputError("render: expected one SCENE file (see loopsim render --help)");
  if (out.empty()) throw InputError("render: --out DIR is required");
  Scene scene = load_scene(pos[0]);
  cli::apply_solver_flags(flags, scene);
  cli::apply_ode_flags(ode_flags, scene);
  if (ode_flags.compare)
    check_frame_instants(scene, fps, ode_flags.values.dt.empty() ? scene.file + ": field 'ode.dt'" : "--ode-dt");
  // llvmpipe allocates and frees large scene buffers every frame: keep them in
  // the heap instead of returning them to the kernel (halves the draw time here)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);

  std::string ffmpeg;
  if (!video.empty()) {
    ffmpeg = render::find_ffmpeg();
    if (ffmpeg.empty()) {
      std::fprintf(stderr, "loopsim: --video: ffmpeg is not on PATH (Debian package ffmpeg): no video is written%s\n",
                   no_png ? "" : "; the PNG frames still are");
      if (no_png) throw InputError("--video with --no-png needs ffmpeg on PATH");
      video.clear();
    }
  }
  // every output checked (and the folder locked) before any work
  check_output_dir("--out", out);
  const DirLock out_lock("--out", out);
  check_output_file("--out", out + "/trajectory.csv");
  if (!video.empty()) {
    check_output_file("--video", video, true);
    check_replaceable("--out", out + "/ffmpeg.log");
  }
  if (!no_png) check_frame_files(out);

  std::unique_ptr<Simulation> sim = make_simulation(scene, cli::simd_from_environment());
  const Scene& sc = sim->scene();  // actuator offsets filled at assembly
  render::MechanismView probe(sc.mechanism);
  CameraSettings cs = sc.render.camera;
  if (camera_given) cli::apply_camera_flag(camera_flag, cs);
  std::unique_ptr<OdeComparison> ode;
  if (ode_flags.compare) ode = std::make_unique<OdeComparison>(*sim);
  const RenderSettings rs = render::with_deviation_plot(sc.render, ode != nullptr);
  const long n_frames = static_cast<long>(std::floor(sc.duration * fps + 1e-9)) + 1;
  render::Camera camera = render::make_camera(probe, cs);
  double t_prepass = 0;
  if (!cs.target || !cs.distance) {  // frame the whole motion
    const auto t0 = std::chrono::steady_clock::now();
    camera = render::frame_bounds(probe, cs, motion_bounds(scene, probe, fps, n_frames, render::view_basis(camera)),
                                  render::free_area(rs, opt.width, opt.height, opt.overlay), opt.width, opt.height);
    t_prepass = seconds_since(t0);
  }
  render::FrameRenderer renderer(sc.mechanism, rs, camera, opt);
  render::PlotHistory history(sc, rs.plots, ode != nullptr);
  TrajectoryCsv csv(out + "/trajectory.csv", sim->dof(), sim->body_names(), ode != nullptr, "--out");
  render::FramePool pool;
  std::unique_ptr<render::VideoPipe> vid;
  if (!video.empty()) {
    vid = std::make_unique<render::VideoPipe>(ffmpeg, video, opt.width, opt.height, fps, out + "/ffmpeg.log");
  }
  render::FrameWriter writer(no_png ? "" : out, vid.get(), threads, 2 * threads + 2, png);

  const double dt = sc.solver.dt;
  Progress progress(n_frames);
  InterruptGuard signals;  // a second Ctrl-C ends the process at once (frames on disk stay valid)
  double t_sim = 0, t_step = 0, t_draw = 0, t_read = 0, t_wait = 0;
  long frames = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID), main0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
  Snapshot snap, ode_snap;
  ComparisonStats stats;
  render::OverlayFrame ov;
  ov.title = sc.name + "  -  " + sc.mechanism.name;
  ov.plots = &history;
  if (ode) ov.ghost = "ODE world (ghost)";
  try {
    for (long k = 0; k < n_frames && !g_interrupted; ++k) {
      // simulate up to the step nearest to t_k = k / fps
      const long target = frame_step(k, fps, dt);
      auto t0 = std::chrono::steady_clock::now();
      // the plots and the comparison's extremes see every step (both worlds
      // where they meet), not only the frame instants; nothing is observed
      // between frames when neither asks for it
      const bool every_step = ode || !rs.plots.empty();
      while (sim->steps() < target && !g_interrupted) {
        const auto ts = std::chrono::steady_clock::now();
        sim->step();
        t_step += seconds_since(ts);
        if (ode) ode->follow();
        if (every_step && sim->steps() < target && (!ode || ode->aligned())) {
          sim->observe(snap);
          if (ode) ode->world().observe(ode_snap);
          stats.record(snap, ode ? &ode_snap : nullptr);
          history.record(snap, ode ? &ode_snap : nullptr);
        }
      }
      if (g_interrupted) break;
      sim->observe(snap);
      if (ode) ode->world().observe(ode_snap);
      stats.record(snap, ode ? &ode_snap : nullptr);
      csv.write(snap, ode ? &ode_snap : nullptr);
      history.record(snap, ode ? &ode_snap : nullptr);
      t_sim += seconds_since(t0);

      t0 = std::chrono::steady_clock::now();
      char more[120];
      int len = std::snprintf(more, sizeof more, "   frame %ld/%ld", k, n_frames - 1);
      if (ode && len > 0 && len < int(sizeof more))
        std::snprintf(more + len, sizeof more - len, "   ODE: %.0f ns/step, deviation %.2e m",
                      1e9 * ode->ode_seconds() / std::max(1L, ode->ode_steps()), stats.last.pos);
      ov.status = render::status_text(snap.t, sc.solver, sim->steps() > 0 ? 1e9 * t_step / sim->steps() : 0.0) + more;
      renderer.draw(snap, opt.overlay ? &ov : nullptr, ode ? &ode_snap : nullptr);
      t_draw += seconds_since(t0);

      if (!no_png || vid) {
        t0 = std::chrono::steady_clock::now();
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
      ++frames;
      progress.update(frames);
    }
  } catch (const SimulationError&) {
    progress.clear();
    csv.flush();
    print_warnings(*sim);  // the warnings of the steps before the stop
    try {
      writer.finish();
      if (vid) vid->finish();
    } catch (const std::runtime_error&) {
    }
    throw;
  } catch (const std::runtime_error& e) {  // a frame or a CSV row could not be written (disk full, ffmpeg gone)
    progress.clear();
    std::string what = e.what();
    try {
      csv.flush();
    } catch (const WriteError& w) {
      what += std::string("; ") + w.what();
    }
    std::fprintf(stderr, "loopsim: render stopped: %s; the frames before it are complete on disk\n", what.c_str());
    return 1;
  }
  const auto t_fin = std::chrono::steady_clock::now();
  try {
    csv.close();
    writer.finish();
    if (vid) vid->finish();
  } catch (const std::runtime_error& e) {
    progress.clear();
    std::fprintf(stderr, "loopsim: render stopped: %s; the frames before it are complete on disk\n", e.what());
    return 1;
  }
  const double t_finish = seconds_since(t_fin);
  const double wall = seconds_since(wall0);
  const double cpu_all = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0, cpu_main = cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - main0;
  progress.clear();

  const double per = 1e3 / std::max(1L, frames);
  const render::FrameWriter::Times wt = writer.times();
  std::string where = out + "/trajectory.csv";
  if (!no_png && frames > 0)
    where = out + "/frame_00000.png .. " + render::FrameWriter::file_name(frames - 1) + ", " + where;
  if (vid) where += ", " + video;
  std::string prepass;  // before the frames, not in their time
  if (t_prepass > 0) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "; camera framed by a %.2f s pre-pass", t_prepass);
    prepass = buf;
  }
  std::string compare;
  if (ode) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "; ODE world: %.0f ns/step (minimal %.0f ns/step), deviation final %.2e m %.2e rad, largest %.2e m "
                  "%.2e rad, largest closure minimal %.2e m ode %.2e m",
                  1e9 * ode->ode_seconds() / std::max(1L, ode->ode_steps()), 1e9 * t_step / std::max(1L, sim->steps()),
                  stats.last.pos, stats.last.rot, stats.largest.pos, stats.largest.rot, stats.closure_max,
                  stats.ode_closure_max);
    compare = buf;
  }
  // main-thread stages are wall time (the critical path); writer stages CPU
  // time; llvmpipe's rasteriser threads get what the process used besides
  std::printf(
      "render %s: %s%ld frames %dx%d (%s%s) in %.2f s = %.1f fps; per frame: main thread sim %.1f ms, draw %.1f ms, "
      "read-back %.1f ms, writer wait %.1f ms; CPU %.1f ms in all: main %.1f, llvmpipe %.1f, FXAA %.1f, PNG %.1f, "
      "files %.1f (%d writer threads)%s%s -> %s\n",
      sc.name.c_str(), g_interrupted ? "interrupted after " : "", frames, opt.width, opt.height,
      render::antialias_name(opt.antialias), opt.overlay ? ", overlay" : "", wall, frames / std::max(wall, 1e-9),
      t_sim * per, t_draw * per, t_read * per, (t_wait + t_finish) * per, cpu_all * per, cpu_main * per,
      (cpu_all - cpu_main - wt.finish - wt.encode - wt.write) * per, wt.finish * per, wt.encode * per, wt.write * per,
      threads, prepass.c_str(), compare.c_str(), where.c_str());
  print_warnings(*sim);
  return g_interrupted ? 130 : 0;
}

}  // namespace loopsim
