// `loopsim render`'s frame loops (cmd_render.cpp reads the command line and
// sets them up), one for a chain scene (Simulation) and one for a graph
// scene (GraphSimulator): per frame instant the steps up to it, its CSV row
// (and plot samples), the frame drawn and handed to the writers; the
// progress bar; and the summary line with the time per frame of each stage.
#pragma once

#include <chrono>
#include <string>

#include "app/cli.hpp"
#include "app/graph_csv.hpp"
#include "app/trajectory_csv.hpp"
#include "render/backends/frame_renderer.hpp"
#include "render/gl/motion_bounds.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/video.hpp"
#include "sim/ode/ode_compare.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_range_check.hpp"
#include "sim/step/graph_simulator.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::render_command {

double seconds_since(std::chrono::steady_clock::time_point t0);
double thread_seconds();  // CPU time of the calling thread

using render::frame_step;  // motion_bounds.hpp

// The command line of `loopsim render`.
struct RenderFlags {
  std::string scene, out, video;
  render::FrameOptions opt;
  double fps = 60.0;
  int threads = 1;
  CameraSettings camera;
  bool camera_given = false, no_png = false;
  render::PngCompression png = render::PngCompression::Fast;
  cli::SolverFlags solver;
  cli::OdeCliFlags ode;
};

// The progress bar on stderr when it is a terminal.
class Progress {
 public:
  explicit Progress(long total);
  void update(long done);
  void clear();

 private:
  long total_;
  bool on_;
  std::chrono::steady_clock::time_point t0_;
  double last_ = -1.0;
};

// What both frame loops share: the renderer and the writers, and what each
// stage took.
struct FrameStages {
  render::FrameRenderer& renderer;
  render::FramePool& pool;
  render::FrameWriter& writer;
  Progress& progress;
  const render::FrameOptions& opt;
  render::VideoPipe* video;    // null: none
  bool read_back;              // the frames go to PNG files or a video
  render::OverlayFrame ov;
  double t_sim = 0, t_step = 0, t_draw = 0, t_read = 0, t_wait = 0;
  long frames = 0;

  FrameStages(render::FrameRenderer& renderer, render::FramePool& pool, render::FrameWriter& writer,
              Progress& progress, const render::FrameOptions& opt, bool pngs, render::VideoPipe* video)
      : renderer(renderer), pool(pool), writer(writer), progress(progress), opt(opt), video(video),
        read_back(pngs || video) {}

 protected:
  // Frame k, drawn last, read back and handed to the writers.
  void hand_off(long k);
  // After a SimulationError: the frames before it finished on disk.
  void close_writers();
  // A frame or a CSV row could not be written (`what`): said on stderr.
  void report_stop(const std::string& what);
};

// The frame loop of a chain scene: what it works with, and what it measured.
class FrameLoop : public FrameStages {
 public:
  Simulation& sim;
  OdeComparison* ode;  // null without --compare-ode
  render::PlotHistory& history;
  TrajectoryCsv& csv;
  bool every_step;             // observe every step, not only the frame instants
  Snapshot snap, ode_snap;
  ComparisonStats stats;

  FrameLoop(Simulation& sim, OdeComparison* ode, render::FrameRenderer& renderer, render::PlotHistory& history,
            TrajectoryCsv& csv, render::FramePool& pool, render::FrameWriter& writer, Progress& progress,
            const render::FrameOptions& opt, bool every_step, bool pngs, render::VideoPipe* video)
      : FrameStages(renderer, pool, writer, progress, opt, pngs, video), sim(sim), ode(ode), history(history),
        csv(csv), every_step(every_step) {}

  // Frames 0 .. n_frames - 1 at `fps` of simulated time (steps of dt), until
  // an interrupt. False when a frame or a CSV row could not be written (disk
  // full, ffmpeg gone: said on stderr); a SimulationError is thrown on once
  // the frames before it are complete on disk.
  bool run(long n_frames, double fps, double dt);
  // Closes the CSV, the PNG writers and the video; false when that failed (said on stderr).
  bool finish();

 private:
  void draw_frames(long n_frames, double fps, double dt);
  // Steps up to `target` and records the snapshot there (the CSV row, the
  // plots, the comparison); false when interrupted first.
  bool simulate_to(long target);
  // Draws frame k and hands it to the writers.
  void draw(long k, long n_frames);
};

// The frame loop of a graph scene: GraphSimulator under the scene's law
// (evaluated after every step for the next, as simulate does); the status
// line and joint key of the overlay, no plots.
class GraphFrameLoop : public FrameStages {
 public:
  GraphSimulator& sim;
  GraphEfforts& law;
  GraphCsv& csv;  // trajectory.csv: simulate's columns, one row per frame
  GraphRangeCheck ranges{Policy::Ignore};  // the scene's "limits", after every step
  double e0 = 0, energy = 0, work = 0, closure_max = 0, kinetic_max = 0;

  GraphFrameLoop(GraphSimulator& sim, GraphEfforts& law, render::FrameRenderer& renderer, GraphCsv& csv,
                 render::FramePool& pool, render::FrameWriter& writer, Progress& progress,
                 const render::FrameOptions& opt, bool pngs, render::VideoPipe* video);

  // As FrameLoop::run and finish.
  bool run(long n_frames, double fps);
  bool finish();

 private:
  void draw_frames(long n_frames, double fps);
  void draw(long k, long n_frames);
  bool efforts_;               // a law other than none: its work is summed per step
  Eigen::VectorXd tau_, q_before_;
  GraphData pose_;             // the body poses drawn (graph_positions at the frame's q)
  std::vector<render::DrawItem> items_;
};

// The summary line: frames, rate, the time per frame of each stage, the outputs.
void print_summary(const Scene& sc, const RenderFlags& f, const FrameLoop& loop, const render::FrameWriter::Times& wt,
                   double wall, double cpu_all, double cpu_main, double t_finish, double t_prepass, bool video);
// The same for a graph scene, with its energy balance and closure.
void print_summary(const std::string& name, const RenderFlags& f, const GraphFrameLoop& loop,
                   const render::FrameWriter::Times& wt, double wall, double cpu_all, double cpu_main, double t_finish,
                   double t_prepass, bool video);

}  // namespace loopsim::render_command
