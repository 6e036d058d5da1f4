// loopsim render SCENE --out DIR [options]: simulate a scene and write its
// frames (PNG sequence and/or an MP4 through ffmpeg) and its trajectory CSV;
// a scene whose mechanism is a graph runs on the general path (render_graph).
#include <malloc.h>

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
#include "app/commands/render_loop.hpp"
#include "app/interrupt.hpp"
#include "app/trajectory_csv.hpp"
#include "render/backends/frame_renderer.hpp"
#include "render/gl/motion_bounds.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/video.hpp"
#include "sim/model/error.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/io/output_file.hpp"
#include "app/graph_scene_start.hpp"
#include "sim/step/graph_simulator.hpp"
#include "sim/step/simulation.hpp"
#include "sim/io/scene_file.hpp"

namespace loopsim {
using namespace render_command;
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
    "A scene whose mechanism is in the graph format runs on the general path (rk4\n"
    "or rk45, projection on, the scene's law), as simulate runs it: the same frames,\n"
    "video and overlay (status line and joint key), trajectory.csv in simulate's\n"
    "graph columns (one row per frame); --method, --projection, --on-defect and\n"
    "the ODE flags are refused.\n"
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

// With the ODE world every frame's instant (frame_step) must be an ODE step too.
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

// Whatever holds a frame's name in `dir` must be a file that may be replaced.
void check_frame_files(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 10 && name.compare(0, 6, "frame_") == 0 && name.compare(name.size() - 4, 4, ".png") == 0)
      check_replaceable("--out", e.path().string());
  }
}

RenderFlags read_render_flags(cli::Args& args) {
  RenderFlags f;
  std::string v;
  f.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  args.value("--out", f.out);
  if (args.value("--size", v)) parse_size(v, f.opt.width, f.opt.height);
  if (args.value("--fps", v)) {
    f.fps = cli::parse_double("--fps", v);
    if (!(f.fps > 0.0 && f.fps <= 1000.0)) throw InputError("--fps: must lie in (0, 1000], got '" + v + "'");
  }
  if (args.value("--camera", v)) {
    parse_camera(v, f.camera);
    f.camera_given = true;
  }
  if (args.value("--aa", v) && !render::parse_antialias(v, f.opt.antialias))
    throw InputError("--aa: unknown anti-aliasing '" + v + "' (fxaa, msaa4, none)");
  args.value("--video", f.video);
  f.no_png = args.flag("--no-png");
  if (args.value("--png", v)) {
    if (v == "small") f.png = render::PngCompression::Small;
    else if (v != "fast") throw InputError("--png: unknown compression '" + v + "' (fast, small)");
  }
  f.opt.overlay = !args.flag("--no-overlay");
  if (args.value("--threads", v)) {
    f.threads = static_cast<int>(cli::parse_long("--threads", v));
    if (f.threads < 1 || f.threads > 64) throw InputError("--threads: must lie in 1..64, got '" + v + "'");
  }
  f.solver = cli::read_solver_flags(args);
  f.ode = cli::read_ode_flags(args);
  const std::vector<std::string> pos = args.positional();
  if (pos.size() != 1) throw InputError("render: expected one SCENE file (see loopsim render --help)");
  if (f.out.empty()) throw InputError("render: --out DIR is required");
  f.scene = pos[0];
  return f;
}

// ffmpeg's path for --video; without ffmpeg on PATH no video is written
// (f.video cleared), which --no-png refuses.
std::string find_video_encoder(RenderFlags& f) {
  std::string ffmpeg;
  if (!f.video.empty()) {
    ffmpeg = render::find_ffmpeg();
    if (ffmpeg.empty()) {
      std::fprintf(stderr, "loopsim: --video: ffmpeg is not on PATH (Debian package ffmpeg): no video is written%s\n",
                   f.no_png ? "" : "; the PNG frames still are");
      if (f.no_png) throw InputError("--video with --no-png needs ffmpeg on PATH");
      f.video.clear();
    }
  }
  return ffmpeg;
}

// The camera: `cs` (the scene's, with --camera over it); where it gives no
// target or distance, framing the whole motion, whose box a pre-pass
// `motion(basis)` finds (its wall time in t_prepass).
template <class Motion>
render::Camera choose_camera(const render::MechanismLayout& probe, const CameraSettings& cs, const RenderSettings& rs,
                             const RenderFlags& f, Motion motion, double& t_prepass) {
  render::Camera camera = render::make_camera(probe, cs);
  t_prepass = 0;
  if (!cs.target || !cs.distance) {  // frame the whole motion
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::AlignedBox3d box;
    try {
      box = motion(render::view_basis(camera));
    } catch (const SimulationError&) {  // the real run reports it
    }
    camera = render::frame_bounds(probe, cs, box, render::free_area(rs, f.opt.width, f.opt.height, f.opt.overlay),
                                  f.opt.width, f.opt.height);
    t_prepass = seconds_since(t0);
  }
  return camera;
}

// The files in --out and the video, checked before any work (the folder
// checked and locked before).
void check_output_files(const RenderFlags& f) {
  check_output_file("--out", f.out + "/trajectory.csv");
  if (!f.video.empty()) {
    check_output_file("--video", f.video, true);
    check_replaceable("--out", f.out + "/ffmpeg.log");
  }
  if (!f.no_png) check_frame_files(f.out);
}

// A graph scene (sim/io/graph_scene.hpp) on the general path.
int render_graph(RenderFlags& f) {
  cli::refuse_chain_solver_flags(f.solver);
  cli::refuse_graph_ode_flags(f.ode, "render");
  GraphScene scene = load_graph_scene(f.scene);
  cli::apply_graph_solver_flags(f.solver, scene);
  const GraphMechanism& g = scene.mechanism.mechanism;
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // as for a chain scene (cmd_render)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  const std::string ffmpeg = find_video_encoder(f);
  check_output_dir("--out", f.out);
  const DirLock out_lock("--out", f.out);
  check_output_files(f);

  std::unique_ptr<GraphSimulator> sim = start_graph_simulator(scene);
  GraphEfforts law(g, scene.law, sim->q(), sim->data().dof);
  const render::GraphView probe(g, sim->q());
  CameraSettings cs;
  if (f.camera_given) cli::apply_camera_flag(f.camera, cs);
  const RenderSettings rs;  // a graph scene has no "render" section: status line and joint key, no plots
  const long n_frames = static_cast<long>(std::floor(scene.duration * f.fps + 1e-9)) + 1;
  double t_prepass = 0;
  const render::Camera camera = choose_camera(probe, cs, rs, f, [&](const Eigen::Matrix3d& basis) {
    std::unique_ptr<GraphSimulator> ahead = start_graph_simulator(scene);
    GraphEfforts ahead_law = law;
    return render::motion_bounds(*ahead, ahead_law, probe, f.fps, n_frames, basis, 3.0, &g_interrupted);
  }, t_prepass);
  render::FrameRenderer renderer(g, sim->q(), rs, camera, f.opt);
  GraphCsv csv(f.out + "/trajectory.csv", g,
               scene.law.kind != GraphLaw::Kind::None ? law.actuated() : std::vector<int>{}, false);
  render::FramePool pool;
  std::unique_ptr<render::VideoPipe> vid;
  if (!f.video.empty())
    vid = std::make_unique<render::VideoPipe>(ffmpeg, f.video, f.opt.width, f.opt.height, f.fps, f.out + "/ffmpeg.log");
  render::FrameWriter writer(f.no_png ? "" : f.out, vid.get(), f.threads, 2 * f.threads + 2, f.png);

  Progress progress(n_frames);
  InterruptGuard signals;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID), main0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
  GraphFrameLoop loop(*sim, law, renderer, csv, pool, writer, progress, f.opt, !f.no_png, vid.get());
  loop.ov.title = scene.name + "  -  " + g.name;
  loop.ranges = GraphRangeCheck(scene.limits);
  if (!loop.run(n_frames, f.fps)) return 1;
  const auto t_fin = std::chrono::steady_clock::now();
  if (!loop.finish()) return 1;
  const double t_finish = seconds_since(t_fin);
  const double wall = seconds_since(wall0);
  const double cpu_all = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0,
               cpu_main = cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - main0;
  progress.clear();
  print_summary(scene.name, f, loop, writer.times(), wall, cpu_all, cpu_main, t_finish, t_prepass, vid != nullptr);
  if (const std::string w = loop.ranges.warning(); !w.empty()) std::fprintf(stderr, "loopsim: %s\n", w.c_str());
  return g_interrupted ? 130 : 0;
}

}  // namespace

int cmd_render(int argc, char** argv) {
  cli::Args args(argc, argv, 2);
  if (args.help()) {
    std::fputs(kHelp.c_str(), stdout);
    std::fputs(cli::kOdeHelp, stdout);
    return 0;
  }
  RenderFlags f = read_render_flags(args);
  if (is_graph_scene(f.scene)) return render_graph(f);
  Scene scene = load_scene(f.scene);
  cli::apply_solver_flags(f.solver, scene);
  cli::apply_ode_flags(f.ode, scene);
  if (f.ode.compare)
    check_frame_instants(scene, f.fps, f.ode.values.dt.empty() ? scene.file + ": field 'ode.dt'" : "--ode-dt");
  // llvmpipe allocates and frees large scene buffers every frame: keep them in
  // the heap instead of returning them to the kernel (halves the draw time here)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  const std::string ffmpeg = find_video_encoder(f);
  // every output checked (and the folder locked) before any work
  check_output_dir("--out", f.out);
  const DirLock out_lock("--out", f.out);
  check_output_files(f);

  std::unique_ptr<Simulation> sim = make_simulation(scene, cli::simd_from_environment());
  const Scene& sc = sim->scene();  // actuator offsets filled at assembly
  render::MechanismView probe(sc.mechanism);
  CameraSettings cs = sc.render.camera;
  if (f.camera_given) cli::apply_camera_flag(f.camera, cs);
  std::unique_ptr<OdeComparison> ode;
  if (f.ode.compare) ode = std::make_unique<OdeComparison>(*sim);
  const RenderSettings rs = render::with_deviation_plot(sc.render, ode != nullptr);
  const long n_frames = static_cast<long>(std::floor(sc.duration * f.fps + 1e-9)) + 1;
  double t_prepass = 0;
  const render::Camera camera = choose_camera(probe, cs, rs, f, [&](const Eigen::Matrix3d& basis) {
    std::unique_ptr<Simulation> ahead = make_simulation(scene, cli::simd_from_environment());
    return render::motion_bounds(*ahead, probe, f.fps, n_frames, basis, 3.0, &g_interrupted);
  }, t_prepass);
  render::FrameRenderer renderer(sc.mechanism, rs, camera, f.opt);
  render::PlotHistory history(sc, rs.plots, ode != nullptr);
  TrajectoryCsv csv(f.out + "/trajectory.csv", sim->dof(), sim->body_names(), ode != nullptr, "--out");
  render::FramePool pool;
  std::unique_ptr<render::VideoPipe> vid;
  if (!f.video.empty()) {
    vid = std::make_unique<render::VideoPipe>(ffmpeg, f.video, f.opt.width, f.opt.height, f.fps, f.out + "/ffmpeg.log");
  }
  render::FrameWriter writer(f.no_png ? "" : f.out, vid.get(), f.threads, 2 * f.threads + 2, f.png);

  Progress progress(n_frames);
  InterruptGuard signals;  // a second Ctrl-C ends the process at once (frames on disk stay valid)
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID), main0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
  // the plots and the comparison's extremes see every step
  const bool every_step = ode || !rs.plots.empty();
  FrameLoop loop(*sim, ode.get(), renderer, history, csv, pool, writer, progress, f.opt, every_step, !f.no_png,
                 vid.get());
  loop.ov.title = sc.name + "  -  " + sc.mechanism.name;
  loop.ov.plots = &history;
  if (ode) loop.ov.ghost = "ODE world (ghost)";
  if (!loop.run(n_frames, f.fps, sc.solver.dt)) return 1;
  const auto t_fin = std::chrono::steady_clock::now();
  if (!loop.finish()) return 1;
  const double t_finish = seconds_since(t_fin);
  const double wall = seconds_since(wall0);
  const double cpu_all = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - cpu0, cpu_main = cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - main0;
  progress.clear();
  print_summary(sc, f, loop, writer.times(), wall, cpu_all, cpu_main, t_finish, t_prepass, vid != nullptr);
  print_warnings(*sim);
  return g_interrupted ? 130 : 0;
}

}  // namespace loopsim
