// The render pipeline around the pixels: the geometry a mechanism is drawn
// with, the frame writer (order, completeness, failures), and `loopsim render`
// (frame times independent of dt, the CSV, Ctrl-C, video, bad input).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "render/output/frame_writer.hpp"
#include "render/output/image.hpp"
#include "render/gl/mechanism_view.hpp"
#include "render/gl/plot_history.hpp"
#include "render/output/video.hpp"
#include "run_loopsim.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::render {
namespace {

namespace fs = std::filesystem;

const int kNoShaderCache = setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
constexpr double kGeomTol = 1e-9;  // m

Snapshot home_snapshot(const Scene& scene) {
  auto sim = make_simulation(scene);
  Snapshot s;
  sim->observe(s);
  return s;
}

double length(const DrawItem& it) { return it.model.col(2).head<3>().cast<double>().norm(); }
Eigen::Vector3d start(const DrawItem& it) { return it.model.col(3).head<3>().cast<double>(); }

// [SECTION] geometry ---------------------------------------------------------------

TEST(MechanismView, StewartLegsHaveTheirRealLengthsAndRadii) {
  const Scene scene = test::scene(test::stewart);
  const MechanismView view(scene.mechanism);
  std::vector<DrawItem> items;
  view.build(home_snapshot(scene), items);
  int lower = 0, upper = 0;
  for (const DrawItem& it : items) {
    if (it.shape != Shape::Cylinder || (it.material != Material::Link && it.material != Material::Rod)) continue;
    EXPECT_NEAR(length(it), 0.70, 1e-6);
    const double r = it.model.col(0).head<3>().cast<double>().norm();
    if (it.material == Material::Link) {
      EXPECT_NEAR(r, 0.03, 1e-6);  // lower cylinder: sqrt(2 * 0.000675 / 1.5)
      ++lower;
    } else {
      EXPECT_NEAR(r, 0.02, 1e-6);  // piston rod: sqrt(2 * 0.0001 / 0.5)
      ++upper;
    }
  }
  EXPECT_EQ(lower, 6);
  EXPECT_EQ(upper, 6);
}

TEST(MechanismView, ShoulderLinksJoinConsecutiveJoints) {
  const Scene scene = test::scene(test::shoulder);
  const MechanismView view(scene.mechanism);
  const Snapshot s = home_snapshot(scene);
  std::vector<DrawItem> items;
  view.build(s, items);
  int links = 0;
  for (const DrawItem& it : items) {
    if (it.shape != Shape::Cylinder || it.material != Material::Link) continue;
    EXPECT_NEAR(length(it), 0.30, 1e-6);
    const Eigen::Vector3d a = start(it), b = a + it.model.col(2).head<3>().cast<double>();
    bool joined = false;  // from joint j to joint j + 1 of one chain
    for (int r = 0; r < 3; ++r)
      for (int j = 0; j < 2; ++j)
        joined = joined || ((a - s.joints[3 * r + j].p).norm() < 1e-6 && (b - s.joints[3 * r + j + 1].p).norm() < 1e-6);
    EXPECT_TRUE(joined) << a.transpose() << " -> " << b.transpose();
    ++links;
  }
  EXPECT_EQ(links, 6);
}

TEST(MechanismView, JointKindsAreRecognised) {
  auto count = [](const MechanismView& v, JointKind k, bool actuated) {
    int n = 0;
    for (const JointSymbol& s : v.joints()) n += (s.kind == k && s.actuated == actuated) ? 1 : 0;
    return n;
  };
  const MechanismView stewart(test::scene(test::stewart).mechanism);
  EXPECT_EQ(count(stewart, JointKind::Universal, false), 6);
  EXPECT_EQ(count(stewart, JointKind::Prismatic, true), 6);
  EXPECT_EQ(count(stewart, JointKind::Spherical, false), 6);
  EXPECT_EQ(stewart.joints().size(), 18u);
  const MechanismView shoulder(test::scene(test::shoulder).mechanism);
  EXPECT_EQ(count(shoulder, JointKind::Revolute, true), 3);
  EXPECT_EQ(count(shoulder, JointKind::Revolute, false), 6);
  EXPECT_EQ(shoulder.joints().size(), 9u);
}

TEST(MechanismView, PlatformPlatePassesThroughTheChainEnds) {
  for (const char* name : {test::stewart, test::shoulder}) {
    const Scene scene = test::scene(name);
    const MechanismView view(scene.mechanism);
    const Snapshot s = home_snapshot(scene);
    std::vector<DrawItem> items;
    view.build(s, items);
    ASSERT_EQ(items[0].shape, Shape::Platform);
    const Eigen::Matrix4d M = items[0].model.cast<double>();
    for (const Eigen::Vector3d& e : s.chain_ends) {
      const Eigen::Vector3d local = M.topLeftCorner<3, 3>().inverse() * (e - M.topRightCorner<3, 1>());
      EXPECT_NEAR(local.z(), 0.0, 1e-5) << name;  // in the plate's mid-plane
    }
  }
}

// [SECTION] frame writer -----------------------------------------------------------

std::shared_ptr<Frame> solid_frame(FramePool& pool, long index, std::uint8_t value) {
  auto f = pool.acquire(64, 48);
  f->index = index;
  std::fill(f->rgba.begin(), f->rgba.end(), value);
  return f;
}

// [SECTION] plots with the ODE world -------------------------------------------------

TEST(PlotHistory, ComparisonAddsTheOdeWorldsSeriesAndTheDeviation) {
  const Scene scene = test::scene(test::stewart);
  auto sim = make_simulation(scene);
  Snapshot a, b;
  sim->observe(a);
  b = a;
  b.bodies[0].x += Eigen::Vector3d(3e-4, 0.0, -4e-4);  // 5e-4 m apart
  b.closure_pos = 2e-6;
  b.energy = a.energy + 0.5;
  b.work = 0.25;
  const std::vector<PlotSettings> ps = {{PlotQuantity::Closure, PlotCorner::TopRight, 5.0},
                                        {PlotQuantity::Energy, PlotCorner::TopRight, 5.0},
                                        {PlotQuantity::Deviation, PlotCorner::BottomRight, 5.0}};
  PlotHistory with(sim->scene(), ps, true);
  with.record(a, &a);
  with.record(a, &b);
  const std::vector<Plot>& p = with.plots();
  ASSERT_EQ(p[0].series.size(), 2u);
  EXPECT_NEAR(p[0].series[1].y.back(), 2e-6, 1e-12);
  ASSERT_EQ(p[1].series.size(), 4u);
  EXPECT_NEAR(p[1].series[2].y.back(), a.energy + 0.5, 1e-4);                // ODE E
  EXPECT_NEAR(p[1].series[3].y.back(), a.energy - a.work + 0.25, 1e-4);      // ODE E0 + W
  ASSERT_EQ(p[2].series.size(), 1u);
  EXPECT_NEAR(p[2].series[0].y.back(), 5e-4, 1e-9);
  EXPECT_LT(p[2].series[0].y.front(), 1e-15) << "the same state: no deviation";
  EXPECT_THROW(with.record(a), std::logic_error) << "the ODE snapshot is required";

  PlotHistory without(sim->scene(), ps, false);
  without.record(a);
  EXPECT_EQ(without.plots()[0].series.size(), 1u);
  EXPECT_EQ(without.plots()[1].series.size(), 2u);
  EXPECT_TRUE(without.plots()[2].series.empty());
  EXPECT_NE(without.plots()[2].note.find("--compare-ode"), std::string::npos);
}

TEST(FrameWriter, WritesEveryFrameCompleteAndInOrder) {
  const fs::path dir = fs::temp_directory_path() / ("loopsim_frame_writer_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  FramePool pool;
  {
    FrameWriter w(dir.string(), nullptr, 3, 2);
    for (long k = 0; k < 12; ++k) w.push(solid_frame(pool, k, static_cast<std::uint8_t>(10 * k)));
    w.finish();
    EXPECT_EQ(w.written(), 12);
  }
  for (long k = 0; k < 12; ++k) {
    const Image im = read_png((dir / FrameWriter::file_name(k)).string());
    ASSERT_EQ(im.width, 64);
    EXPECT_EQ(im.rgb[0], 10 * k);
  }
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  fs::remove_all(dir);
}

TEST(FrameWriter, ReportsAFailedWrite) {
  FramePool pool;
  FrameWriter w("/nonexistent/loopsim", nullptr, 2, 2);
  EXPECT_THROW(
      {
        for (long k = 0; k < 50; ++k) w.push(solid_frame(pool, k, 0));
        w.finish();
      },
      std::runtime_error);
}

// Both PNG compressions decode to the pixels they were given (a frame-like
// image: flat areas, rows repeating the one above, noise) and give the same
// bytes twice; `small` is libdeflate's stream, `fast` render/output/image.cpp's own.
TEST(Png, BothCompressionsRoundTripAndAreDeterministic) {
  // 1000x400: more than one 1 MiB block; 11000x2: a row beyond deflate's 32 KiB distance (fast falls back)
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {97, 61}, {640, 360}, {1000, 400}, {11000, 2}}) {
    const size_t row = static_cast<size_t>(w) * 3 + 1;
    std::vector<std::uint8_t> rows(row * h);
    std::uint32_t seed = 12345;
    for (int y = 0; y < h; ++y) {
      rows[row * y] = 0;
      for (size_t i = 1; i < row; ++i) {
        seed = seed * 1103515245u + 12345u;
        std::uint8_t& c = rows[row * y + i];
        if (y % 7 == 3 && y > 0) c = rows[row * (y - 1) + i];        // the row above
        else if ((i / 90) % 3 == 0) c = static_cast<std::uint8_t>(200 + y % 5);  // flat
        else c = static_cast<std::uint8_t>(seed >> 16);              // noise
      }
    }
    for (PngCompression how : {PngCompression::Fast, PngCompression::Small}) {
      const std::vector<std::uint8_t> png = encode_png_scanlines(rows.data(), w, h, how);
      EXPECT_EQ(png, encode_png_scanlines(rows.data(), w, h, how));
      const fs::path f = fs::temp_directory_path() / ("loopsim_png_" + std::to_string(getpid()) + ".png");
      write_file_atomic(f.string(), png);
      const Image im = read_png(f.string());
      fs::remove(f);
      ASSERT_EQ(im.width, w);
      ASSERT_EQ(im.height, h);
      for (int y = 0; y < h; ++y)
        ASSERT_TRUE(std::equal(im.rgb.begin() + 3 * w * y, im.rgb.begin() + 3 * w * (y + 1), rows.begin() + row * y + 1))
            << w << "x" << h << (how == PngCompression::Fast ? " fast" : " small") << ", row " << y;
    }
  }
}

// [SECTION] loopsim render -----------------------------------------------------------

using Result = loopsim::test::RunResult;
using loopsim::test::slurp;

pid_t spawn(const std::vector<std::string>& args, const fs::path& dir, const char* path_env = nullptr) {
  return loopsim::test::spawn_loopsim(args, dir, path_env);
}

Result wait_for(pid_t pid, const fs::path& dir) { return loopsim::test::wait_loopsim(pid, dir); }

class RenderCli : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = loopsim::test::fresh_test_dir("loopsim_render");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  Result run(std::vector<std::string> args, const char* path_env = nullptr) {
    return wait_for(spawn(args, dir, path_env), dir);
  }
  std::vector<double> csv_times(const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<double> t;
    while (std::getline(in, line)) t.push_back(std::stod(line.substr(0, line.find(','))));
    return t;
  }
  int frames_in(const fs::path& d) {
    int n = 0;
    while (fs::exists(d / FrameWriter::file_name(n))) ++n;
    return n;
  }
};

TEST_F(RenderCli, FramesEveryOneOverFpsOfSimulatedTimeWhateverTheStep) {
  for (const char* dt : {"0.001", "0.0005"}) {
    const fs::path out = dir / (std::string("dt") + dt);
    const Result r = run({"render", test::scene_path(test::stewart), "--out", out.string(), "--size", "160x120",
                          "--fps", "10", "--duration", "0.5", "--dt", dt});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err, "") << "no progress bar when stderr is not a terminal";
    EXPECT_NE(r.out.find("6 frames 160x120"), std::string::npos) << r.out;
    EXPECT_EQ(frames_in(out), 6);
    EXPECT_FALSE(fs::exists(out / FrameWriter::file_name(6)));
    const std::vector<double> t = csv_times(out / "trajectory.csv");
    ASSERT_EQ(t.size(), 6u);
    for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(t[k], 0.1 * k, 1e-9);
    const Image im = read_png((out / FrameWriter::file_name(5)).string());
    EXPECT_EQ(im.width, 160);
    EXPECT_EQ(im.height, 120);
  }
  // a frame rate the step does not divide: each frame at the step nearest to k / fps
  const Result r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "fps7").string(), "--size",
                        "160x120", "--fps", "7", "--duration", "1", "--no-png"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> t = csv_times(dir / "fps7" / "trajectory.csv");
  ASSERT_EQ(t.size(), 8u);
  for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(t[k], k / 7.0, 0.5e-3 + 1e-12);
  EXPECT_EQ(frames_in(dir / "fps7"), 0);
}

// The same run writes the same PNG files, byte for byte (no overlay: its
// status line shows the measured ns per step).
TEST_F(RenderCli, PngFilesAreTheSameFromRunToRun) {
  for (const char* run_name : {"a", "b"}) {
    const Result r = run({"render", test::scene_path(test::stewart), "--out", (dir / run_name).string(), "--size",
                          "320x180", "--fps", "10", "--duration", "0.3", "--no-overlay"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  for (int k = 0; k < 4; ++k) {
    const std::string a = slurp(dir / "a" / FrameWriter::file_name(k));
    EXPECT_GT(a.size(), 1000u) << k;
    EXPECT_EQ(a, slurp(dir / "b" / FrameWriter::file_name(k))) << k;
  }
}

TEST_F(RenderCli, CtrlCLeavesEveryFinishedFrameValidAndInOrder) {
  const fs::path out = dir / "frames", mp4 = dir / "v.mp4";
  const bool video = !find_ffmpeg().empty();
  std::vector<std::string> args{"render", test::scene_path(test::stewart), "--out", out.string(), "--size", "320x240",
                                "--duration", "5"};
  if (video) args.insert(args.end(), {"--video", mp4.string()});
  const pid_t pid = spawn(args, dir);
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(out / FrameWriter::file_name(3)) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out / FrameWriter::file_name(3)));
  kill(pid, SIGINT);
  const Result r = wait_for(pid, dir);
  EXPECT_EQ(r.code, 130) << r.out << r.err;
  EXPECT_NE(r.out.find("interrupted after"), std::string::npos) << r.out;
  const int n = frames_in(out);
  EXPECT_GE(n, 4);
  EXPECT_LT(n, 301);
  int files = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
    EXPECT_TRUE(e.path().extension() == ".png" || e.path().extension() == ".csv" || e.path().extension() == ".log")
        << e.path();
    if (e.path().extension() == ".png") ++files;
  }
  EXPECT_EQ(files, n) << "no gaps";
  for (int k = 0; k < n; ++k) EXPECT_EQ(read_png((out / FrameWriter::file_name(k)).string()).width, 320);
  EXPECT_EQ(csv_times(out / "trajectory.csv").size(), static_cast<size_t>(n));
  if (!video) return;
  const std::string probe = "ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 " +
                            mp4.string() + " > " + (dir / "probe.txt").string();
  ASSERT_EQ(std::system(probe.c_str()), 0) << "the video is closed cleanly";
  EXPECT_EQ(slurp(dir / "probe.txt"), std::to_string(n) + "\n");
}

// shoulder-coast with the actuated joints kept independent runs into the
// direct-kinematic singularity near t = 3.98 s (test_cli): the frames up to
// there stay on disk, complete and in order.
TEST_F(RenderCli, SimulationFailureKeepsTheFramesSoFar) {
  std::ifstream in(test::scene_path("shoulder-coast"));
  nlohmann::json j = nlohmann::json::parse(in);
  j["mechanism"] = std::string(LOOPSIM_ASSETS) + "/mechanisms/planar_shoulder.json";
  j["solver"]["singular_rcond_min"] = 1e-4;
  const fs::path f = dir / "singular.json", out = dir / "frames";
  std::ofstream(f) << j.dump(2);
  const Result r = run({"render", f.string(), "--out", out.string(), "--size", "160x120", "--fps", "10", "--method",
                        "hocm", "--independent", "actuated"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("condition number"), std::string::npos) << r.err;
  const int n = frames_in(out);
  EXPECT_EQ(n, 40) << "t = 0.0 .. 3.9 s";
  for (int k = 0; k < n; ++k) EXPECT_EQ(read_png((out / FrameWriter::file_name(k)).string()).width, 160);
  EXPECT_EQ(csv_times(out / "trajectory.csv").size(), static_cast<size_t>(n));
}

TEST_F(RenderCli, VideoIsH264InMp4) {
  ASSERT_FALSE(find_ffmpeg().empty()) << "ffmpeg is not on PATH (scripts/deps.sh installs it)";
  const fs::path mp4 = dir / "v.mp4";
  const Result r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size", "161x121",
                        "--fps", "10", "--duration", "0.3", "--video", mp4.string(), "--no-png"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_EQ(frames_in(dir / "f"), 0);
  const std::string probe = "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                            "stream=codec_name,pix_fmt,nb_read_frames,width -of csv=p=0 " + mp4.string() + " > " +
                            (dir / "probe.txt").string();
  ASSERT_EQ(std::system(probe.c_str()), 0);
  EXPECT_EQ(slurp(dir / "probe.txt"), "h264,162,yuv420p,4\n");  // odd sizes padded to even
}

TEST_F(RenderCli, SaysSoWhenFfmpegIsMissing) {
  const Result r = run({"render", test::scene_path(test::shoulder), "--out", (dir / "f").string(), "--size", "160x120",
                        "--fps", "10", "--duration", "0.1", "--video", (dir / "v.mp4").string()},
                       "/nonexistent");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("ffmpeg is not on PATH"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "v.mp4"));
  EXPECT_EQ(frames_in(dir / "f"), 2) << "the PNG frames are still written";
}

TEST_F(RenderCli, BadInputIsExitCodeTwo) {
  const std::string scene = test::scene_path(test::shoulder), out = (dir / "f").string();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--size", "10x10"}, {"--size", "640"}, {"--camera", "10,20"}, {"--camera", "0,95,2"},
        {"--fps", "0"}, {"--aa", "ssaa"}, {"--threads", "0"}}) {
    std::vector<std::string> args{"render", scene, "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << extra[0] << " " << extra[1] << ": " << r.err;
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
  }
  EXPECT_EQ(run({"render", scene}).code, 2) << "--out is required";
}

TEST_F(RenderCli, SceneRenderSectionIsReadStrictly) {
  std::ifstream in(test::scene_path(test::shoulder));
  nlohmann::json j = nlohmann::json::parse(in);
  j["mechanism"] = std::string(LOOPSIM_ASSETS) + "/mechanisms/planar_shoulder.json";
  j["render"]["camera"]["zoom"] = 2;
  const fs::path f = dir / "bad.json";
  std::ofstream(f) << j.dump(2);
  const Result r = run({"render", f.string(), "--out", (dir / "f").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("render.camera.zoom"), std::string::npos) << r.err;
  j["render"]["camera"].erase("zoom");
  j["render"]["plots"][0]["quantity"] = "torque";
  std::ofstream(f) << j.dump(2);
  const Result q = run({"render", f.string(), "--out", (dir / "f").string()});
  EXPECT_EQ(q.code, 2);
  EXPECT_NE(q.err.find("unknown plot quantity 'torque'"), std::string::npos) << q.err;
}

// render --compare-ode: both worlds in the CSV, the ghost in the frames, the
// comparison in the summary line.
TEST_F(RenderCli, CompareOdeWritesBothWorldsAndDrawsTheGhost) {
  const std::string scene = test::scene_path(test::stewart);
  const std::vector<std::string> common = {"--size", "320x180", "--fps", "10", "--duration", "0.3"};
  std::vector<std::string> a = {"render", scene, "--out", (dir / "cmp").string(), "--compare-ode"};
  a.insert(a.end(), common.begin(), common.end());
  const Result r = run(a);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("; ODE world: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("largest closure minimal"), std::string::npos) << r.out;
  EXPECT_EQ(frames_in(dir / "cmp"), 4);

  std::ifstream in(dir / "cmp" / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) cols.push_back(line);
  auto col = [&](const std::string& name) { return std::find(cols.begin(), cols.end(), name) - cols.begin(); };
  for (const char* name : {"ode.platform.x", "ode.closure_pos", "ode.energy", "dev_pos", "dev_rot"})
    ASSERT_LT(col(name), static_cast<long>(cols.size())) << name << " missing from the CSV header";
  std::vector<double> dev;
  while (std::getline(in, line)) {
    std::vector<double> v;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) v.push_back(std::stod(line));
    ASSERT_EQ(v.size(), cols.size());
    dev.push_back(v[col("dev_pos")]);
  }
  ASSERT_EQ(dev.size(), 4u);
  EXPECT_LT(dev[0], 1e-12) << "both worlds start at the same pose";
  for (double d : dev) EXPECT_LT(d, 1e-3) << "the two worlds track the same motion";

  // the same frames without the ODE world: the ghost is what differs
  std::vector<std::string> b = {"render", scene, "--out", (dir / "plain").string()};
  b.insert(b.end(), common.begin(), common.end());
  ASSERT_EQ(run(b).code, 0);
  const ImageDiff d = compare_images(read_png((dir / "plain" / FrameWriter::file_name(3)).string()),
                                     read_png((dir / "cmp" / FrameWriter::file_name(3)).string()), 24);
  EXPECT_GT(d.fraction, 0.02) << "the ghost over the mechanism and the deviation plot";
}

TEST_F(RenderCli, CompareOdeFlagsAreChecked) {
  const std::string scene = test::scene_path(test::stewart), out = (dir / "f").string();
  const Result no_compare = run({"render", scene, "--out", out, "--ode-stepper", "quick"});
  EXPECT_EQ(no_compare.code, 2);
  EXPECT_NE(no_compare.err.find("need --compare-ode"), std::string::npos) << no_compare.err;
  const Result stepper = run({"render", scene, "--out", out, "--compare-ode", "--ode-stepper", "fast"});
  EXPECT_EQ(stepper.code, 2);
  EXPECT_NE(stepper.err.find("--ode-stepper"), std::string::npos) << stepper.err;
  // 0.5 ms divides the control period but not the frame at 1/7 s (571 steps of 0.25 ms)
  const Result frames = run({"render", scene, "--out", out, "--compare-ode", "--dt", "0.00025", "--ode-dt", "0.0005",
                             "--fps", "7", "--duration", "0.5"});
  EXPECT_EQ(frames.code, 2);
  EXPECT_NE(frames.err.find("--ode-dt"), std::string::npos) << frames.err;
  EXPECT_NE(frames.err.find("frame 1"), std::string::npos) << frames.err;
  EXPECT_FALSE(fs::exists(dir / "f" / FrameWriter::file_name(0))) << "bad input is caught before any frame";
}

// A graph scene renders on the general path: the frames at 1/fps of simulated
// time, trajectory.csv in simulate's graph columns, one row per frame.
TEST_F(RenderCli, GraphSceneRendersItsFramesAndCsv) {
  const fs::path out = dir / "f";
  const Result r = run({"render", test::scene_path("four-bar-swing"), "--out", out.string(), "--size", "160x120",
                        "--fps", "10", "--duration", "0.5"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("render four-bar-swing: 6 frames 160x120"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("general path (graph: 3 joints, 1 loop, 1 DOF)"), std::string::npos) << r.out;
  EXPECT_EQ(frames_in(out), 6);
  std::ifstream in(out / "trajectory.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,crank.pin,coupler.pin,rocker.base,crank.pin.rate,coupler.pin.rate,rocker.base.rate,energy,work,"
                    "closure");
  const std::vector<double> t = csv_times(out / "trajectory.csv");
  ASSERT_EQ(t.size(), 6u);
  for (size_t k = 0; k < t.size(); ++k) EXPECT_NEAR(t[k], 0.1 * k, 1e-9);
  const Image im = read_png((out / FrameWriter::file_name(5)).string());
  EXPECT_EQ(im.width, 160);
  // the general path and the frame loop agree: the last row is simulate's row at t = 0.5 s
  const Result sim = run({"simulate", test::scene_path("four-bar-swing"), "--out", (dir / "s.csv").string(),
                          "--duration", "0.5"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  std::ifstream a(out / "trajectory.csv"), b(dir / "s.csv");
  std::string last_a, last_b, line;
  while (std::getline(a, line)) last_a = line;
  while (std::getline(b, line)) last_b = line;
  EXPECT_EQ(last_a, last_b);
}

// The flags of a chain scene that a graph scene does not take: one line
// naming the flag, exit 2, before any frame.
TEST_F(RenderCli, GraphSceneRefusesChainFlagsByName) {
  const std::string scene = test::scene_path("five-bar-swing"), out = (dir / "f").string();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--method", "hocm"}, {"--integrator", "heun"}, {"--tol", "1e-9"},
        {"--projection", "off"}, {"--independent", "sometimes"}, {"--on-defect", "warn"}, {"--compare-ode"},
        {"--ode-erp", "0.3"}, {"--dt", "0"}, {"--duration", "-1"}}) {
    std::vector<std::string> args{"render", scene, "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << extra[0] << ": " << r.err;
    EXPECT_NE(r.err.find(extra[0]), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "f" / FrameWriter::file_name(0))) << extra[0];
  }
}

}  // namespace
}  // namespace loopsim::render
