// loopsim view under a virtual display: an Xvfb started here (-displayfd: a
// free display number, no race with other tests), scripted sessions
// (--script, the "frames" clock: the same run on any machine), and what they
// must show: the window draws what render draws, pause and step, live tuning
// equals simulate with the tuned scene, the perturbation's work is in the
// energy balance, save -> simulate reproduces the window's run, a stop keeps
// the window, and no display is exit 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "render/output/image.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const int kNoShaderCache = setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);

// the golden tolerance of tests/render/test_render_golden.cpp
constexpr int kThreshold = 24, kFineThreshold = 6;
constexpr double kMaxFraction = 2e-4, kMaxFineFraction = 2e-3;

class Xvfb : public ::testing::Environment {
 public:
  void SetUp() override {
    int fd[2];
    ASSERT_EQ(pipe(fd), 0);
    pid_ = fork();
    if (pid_ == 0) {
      close(fd[0]);
      const std::string out = std::to_string(fd[1]);
      execlp("Xvfb", "Xvfb", "-displayfd", out.c_str(), "-screen", "0", "1280x720x24", "-nolisten", "tcp", nullptr);
      _exit(127);
    }
    close(fd[1]);
    std::string number;
    char c;
    while (read(fd[0], &c, 1) == 1 && c != '\n') number += c;
    close(fd[0]);
    ASSERT_FALSE(number.empty()) << "Xvfb did not start (Debian package xvfb; scripts/deps.sh installs it)";
    setenv("DISPLAY", (":" + number).c_str(), 1);
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }

 private:
  pid_t pid_ = -1;
};
const auto* kXvfb = ::testing::AddGlobalTestEnvironment(new Xvfb);

json read_json(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return json::parse(in);
}

void write_json(const fs::path& p, const json& j) { std::ofstream(p) << j.dump(2); }

// The reference scene with the status box off (its text names the frame and
// the step time, which differ between the two front ends by design).
fs::path scene_copy(const fs::path& dir, const std::string& name, const std::function<void(json&)>& edit = {},
                    const std::string& as = "") {
  json j = read_json(fs::path(LOOPSIM_ASSETS) / "scenes" / (name + ".json"));
  if (j.contains("mechanism") && j["mechanism"].is_string()) {
    const fs::path m = j["mechanism"].get<std::string>();
    if (m.is_relative()) j["mechanism"] = (fs::path(LOOPSIM_ASSETS) / "scenes" / m).lexically_normal().string();
  }
  if (edit) edit(j);
  const fs::path p = dir / ((as.empty() ? name : as) + ".json");
  write_json(p, j);
  return p;
}

RunResult view(const fs::path& dir, const fs::path& scene, const json& actions, std::vector<std::string> extra = {}) {
  const json script = {{"clock", "frames"}, {"fps", 60}, {"actions", actions}};
  write_json(dir / "script.json", script);
  std::vector<std::string> args{"view", scene.string(), "--script", (dir / "script.json").string(), "--out", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_loopsim(args, dir);
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(View, NoDisplayIsExitTwoWithTheMessage) {
  ScratchDir d("view_nodisplay");
  const RunResult r = run_loopsim({"view", (fs::path(LOOPSIM_ASSETS) / "scenes/stewart-track.json").string()}, d.path(),
                                  nullptr, [] {
                                    unsetenv("DISPLAY");
                                    unsetenv("WAYLAND_DISPLAY");
                                  });
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no display"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("loopsim render"), std::string::npos) << r.err;
  if (!HasFailure()) d.remove();
}

TEST(View, BadScriptAndSceneAreExitTwoNamingTheField) {
  ScratchDir d("view_bad");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  RunResult r = view(d.path(), scene, json::array({{{"at", 0}, {"set", "kq"}, {"value", 1}}}));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("actions[0]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("kq"), std::string::npos) << r.err;
  r = view(d.path(), scene, json::array({{{"at", 0}, {"set", "kp"}, {"value", -5}}, {{"at", 1}, {"quit", true}}}));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'kp'"), std::string::npos) << r.err;
  // every scripted output that cannot be written, one per run: exit 1 with
  // the path named, and the run itself goes on to its quit
  for (const char* what : {"save", "screenshot", "dump", "record"}) {
    const std::string out = std::string("/proc/no/such/dir/") + what + (std::string(what) == "record" ? "" : ".out");
    r = view(d.path(), scene, json::array({{{"at", 0}, {what, out}}, {{"at", 0.1}, {"quit", true}}}));
    EXPECT_EQ(r.code, 1) << what << ": " << r.err;
    EXPECT_NE(r.err.find(out), std::string::npos) << what << ": " << r.err;
    EXPECT_NE(r.err.find("could not be written"), std::string::npos) << what << ": " << r.err;
  }
  r = run_loopsim({"view", scene.string(), "--speed", "40"}, d.path());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--speed"), std::string::npos) << r.err;
  if (!HasFailure()) d.remove();
}

// A script refused before the window opens, run without a display (a window
// would be "no display"), under a 1 GiB address-space limit and a 10 s alarm:
// exit 2, one line naming the script, the action's index and the field.
void expect_script_refused(const fs::path& dir, const fs::path& scene, const std::string& text, const std::string& field) {
  const fs::path script = dir / "refused.json";
  std::ofstream(script) << text;
  const RunResult r = run_loopsim({"view", scene.string(), "--script", script.string(), "--out", dir.string()}, dir,
                                  nullptr, [] {
                                    unsetenv("DISPLAY");
                                    unsetenv("WAYLAND_DISPLAY");
                                    alarm(10);
                                    const rlimit as{1ul << 30, 1ul << 30};
                                    setrlimit(RLIMIT_AS, &as);
                                  });
  EXPECT_EQ(r.code, 2) << text << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(script.string() + ": field '" + field + "'"), std::string::npos) << text << "\n" << r.err;
}

json frames_script(double fps, const json& actions) { return {{"clock", "frames"}, {"fps", fps}, {"actions", actions}}; }

const json kQuit = {{"at", 0.1}, {"quit", true}};

TEST(View, ScriptFpsOutsideOneToAThousandIsRefused) {
  ScratchDir d("view_fps");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  for (const double fps : {1e-300, 0.001, 0.5, 1001.0})
    expect_script_refused(d.path(), scene, frames_script(fps, json::array({kQuit})).dump(), "fps");
  // the frame cap's wait is at most a second too
  const RunResult r = run_loopsim({"view", scene.string(), "--fps-cap", "0.001"}, d.path(), nullptr, [] { unsetenv("DISPLAY"); });
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--fps-cap: must be 0 (no cap) or lie in 1..1000"), std::string::npos) << r.err;
  if (!HasFailure()) d.remove();
}

// 1e6 s of drag at 1000 fps were 1e9 mouse events made before the window
// opened (3.9 GB); 1e300 overflowed an int. Every number has its range.
TEST(View, ScriptNumbersOutsideTheirRangesAreRefused) {
  ScratchDir d("view_ranges");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  auto drag = [](double duration) {
    return json{{"at", 0}, {"drag", {{"from", {0, 0}}, {"to", {10, 10}}, {"duration", duration}}}};
  };
  const std::vector<std::pair<json, std::string>> cases{
      {drag(1e6), "actions[0].drag.duration"},
      {drag(3e6), "actions[0].drag.duration"},
      {drag(1e300), "actions[0].drag.duration"},
      {{{"at", 0}, {"drag", {{"from", {1e300, 0}}, {"to", {10, 10}}}}}, "actions[0].drag.from"},
      {{{"at", 0}, {"drag", {{"from_world", {0, 0, 1e300}}, {"by", {10, 10}}}}}, "actions[0].drag.from_world"},
      {{{"at", 0}, {"mouse", "move"}, {"x", 1e300}, {"y", 0}}, "actions[0].x"},
      {{{"at", 0}, {"scroll", 1e300}}, "actions[0].scroll"},
      {{{"at", 1e300}, {"key", "space"}}, "actions[0].at"},
  };
  for (const auto& [action, field] : cases)
    expect_script_refused(d.path(), scene, frames_script(1000, json::array({action, kQuit})).dump(), field);
  // the drags' events together are bounded too: 20 drags of 60 s at 1000 fps
  json many = json::array();
  for (int i = 0; i < 20; ++i) many.push_back(drag(60));
  expect_script_refused(d.path(), scene, frames_script(1000, many).dump(), "actions[16].drag");
  if (!HasFailure()) d.remove();
}

// Every value is checked at the start, the last action's too, not when it plays.
TEST(View, TheWholeScriptIsCheckedBeforeTheWindowOpens) {
  ScratchDir d("view_whole");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  const json first = {{"at", 0}, {"key", "space"}};
  const std::vector<std::pair<json, std::string>> cases{
      {{{"at", 5}, {"set", "kp"}, {"value", -5}}, "actions[1].value"},
      {{{"at", 5}, {"set", "dt"}, {"value", 0.5}}, "actions[1].value"},
      {{{"at", 5}, {"set", "effort[7]"}, {"value", 1}}, "actions[1].value"},
      {{{"at", 5}, {"set", "law"}, {"value", "csv"}}, "actions[1].value"},
      {{{"at", 5}, {"set", "speed"}, {"value", 100}}, "actions[1].value"},
      {{{"at", 5}, {"set", "ode.erp"}, {"value", 2}}, "actions[1].value"},
      {{{"at", 5}, {"set", "camera.azimuth"}, {"value", 1e300}}, "actions[1].value"},
      {{{"at", 5}, {"set", "camera.distance"}, {"value", 0}}, "actions[1].value"},
      {{{"at", 5}, {"set", "follow"}, {"value", 1}}, "actions[1].value"},
      {{{"at", 5}, {"quit", false}}, "actions[1].quit"},
      {{{"at", 5}, {"restart", false}}, "actions[1].restart"},
      {{{"at", 5}, {"save", std::string("a\0b.json", 8)}}, "actions[1].save"},
      {{{"at", 5}, {"screenshot", std::string("\0", 1)}}, "actions[1].screenshot"},
      {{{"at", 5}, {"dump", "a.json"}, {"save", "b.json"}}, "actions[1].dump"},
  };
  for (const auto& [action, field] : cases)
    expect_script_refused(d.path(), scene, frames_script(60, json::array({first, action})).dump(), field);
  // a NaN or Infinity literal names its field as every other error does
  expect_script_refused(d.path(), scene, R"({"clock": "frames", "fps": NaN, "actions": []})", "fps");
  expect_script_refused(d.path(), scene, R"({"actions": [{"at": 0, "scroll": -Infinity}]})", "actions[0].scroll");
  if (!HasFailure()) d.remove();
}

// The frames clock at 1 fps, 16x speed and dt = 1 us asks for 16 million
// steps in one frame: SIGTERM still ends the run within a second (exit 130).
TEST(View, SigtermEndsALongFrameWithExit130) {
  ScratchDir d("view_sigterm");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  write_json(d.path() / "long.json", frames_script(1, json::array({{{"at", 0}, {"dump", "up.json"}}, {{"at", 1000}, {"quit", true}}})));
  const pid_t pid = spawn_loopsim({"view", scene.string(), "--script", (d.path() / "long.json").string(), "--out",
                                   d.path().string(), "--speed", "16", "--dt", "0.000001", "--on-defect", "ignore"},
                                  d.path());
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(d.path() / "up.json") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // inside the second frame's steps
  kill(pid, SIGTERM);
  const auto sent = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0 && std::chrono::steady_clock::now() - sent < std::chrono::seconds(20))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  if (seconds >= 20) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  const RunResult r = {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), "", slurp(d.path() / "stderr.txt")};
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_LT(seconds, 2.0) << r.err;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  if (!HasFailure()) d.remove();
}

// The window's frame at t = 1 s against render's frame 60 at 60 fps: the same
// drawing code in a GLX window and in OSMesa, within the golden tolerance.
// The scene's camera (stewart-track's "render.camera"), given to the window.
constexpr const char* kSceneCamera = "-55,18,3.5,0.55,0.4,0.45";
TEST(View, ScreenshotMatchesTheRenderFrameOfTheSameState) {
  ScratchDir d("view_shot");
  const fs::path scene = scene_copy(d.path(), "stewart-track", [](json& j) { j["render"]["info"] = false; });
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0}, {"set", "panel"}, {"value", false}},
                                        {{"at", 1.0}, {"screenshot", "window.png"}},
                                        {{"at", 1.05}, {"quit", true}}}),
                           {"--camera", kSceneCamera});  // the window frames its own view without it
  ASSERT_EQ(v.code, 0) << v.err;
  const RunResult r = run_loopsim({"render", scene.string(), "--out", (d.path() / "frames").string(), "--duration",
                                   "1.0", "--fps", "60", "--aa", "none"},
                                  d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const render::Image window = render::read_png((d.path() / "window.png").string());
  const render::Image frame = render::read_png((d.path() / "frames/frame_00060.png").string());
  const render::ImageDiff coarse = render::compare_images(frame, window, kThreshold);
  const render::ImageDiff fine = render::compare_images(frame, window, kFineThreshold);
  ASSERT_TRUE(coarse.same_size) << window.width << "x" << window.height;
  EXPECT_LE(coarse.fraction, kMaxFraction) << coarse.differing << " pixels differ by more than " << kThreshold;
  EXPECT_LE(fine.fraction, kMaxFineFraction) << fine.differing << " pixels differ by more than " << kFineThreshold;
  // and the comparison sees a different state: the frame 0.1 s earlier differs
  const render::Image early = render::read_png((d.path() / "frames/frame_00054.png").string());
  EXPECT_GT(render::compare_images(early, window, kThreshold).fraction, 10 * kMaxFraction);
  if (!HasFailure()) d.remove();
}

TEST(View, PauseStopsTimeAndStepAdvancesOneControlPeriod) {
  ScratchDir d("view_pause");
  const fs::path scene = scene_copy(d.path(), "stewart-track", [](json& j) { j["actuator"]["period"] = 0.004; });
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0.5}, {"key", "space"}},
                                        {{"at", 0.6}, {"dump", "a.json"}},
                                        {{"at", 1.2}, {"dump", "b.json"}},
                                        {{"at", 1.3}, {"key", "right"}},
                                        {{"at", 1.4}, {"dump", "c.json"}},
                                        {{"at", 1.5}, {"key", "space"}},
                                        {{"at", 2.0}, {"dump", "d.json"}},
                                        {{"at", 2.05}, {"quit", true}}}));
  ASSERT_EQ(v.code, 0) << v.err;
  const json a = read_json(d.path() / "a.json"), b = read_json(d.path() / "b.json"), c = read_json(d.path() / "c.json"),
             e = read_json(d.path() / "d.json");
  EXPECT_TRUE(a["paused"].get<bool>());
  EXPECT_EQ(a["steps"], b["steps"]) << "time ran while paused";
  EXPECT_EQ(a["t"], b["t"]);
  EXPECT_NEAR(a["t"].get<double>(), 0.5, 0.02);
  EXPECT_EQ(c["steps"].get<long>() - b["steps"].get<long>(), 4) << "one control period of 4 ms at dt = 1 ms";
  EXPECT_NEAR(c["t"].get<double>() - b["t"].get<double>(), 0.004, 1e-12);
  EXPECT_NEAR(e["t"].get<double>() - c["t"].get<double>(), 0.5, 0.02) << "resumed at speed 1";
  if (!HasFailure()) d.remove();
}

// Rows of two trajectory CSVs at the same times must be the same text.
void expect_same_rows(const fs::path& a, const fs::path& b, size_t at_least) {
  const std::vector<std::string> x = lines(a), y = lines(b);
  const size_t n = std::min(x.size(), y.size());
  ASSERT_GE(n, at_least) << a << " " << x.size() << " rows, " << b << " " << y.size();
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(x[i], y[i]) << "row " << i;
}

TEST(View, KpTunedInTheWindowGivesSimulatesTrajectory) {
  ScratchDir d("view_kp");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0}, {"set", "kp"}, {"value", 4000}},
                                        {{"at", 0}, {"set", "kd"}, {"value", 150}},
                                        {{"at", 0.1}, {"key", "space"}},
                                        {{"at", 0.75}, {"quit", true}}}),
                           {"--paused", "--csv", (d.path() / "view.csv").string()});
  ASSERT_EQ(v.code, 0) << v.err;
  const fs::path tuned = scene_copy(d.path(), "stewart-track", [](json& j) {
    j["actuator"]["kp"] = 4000;
    j["actuator"]["kd"] = 150;
    j["duration"] = 0.5;
  }, "tuned");
  const RunResult s = run_loopsim({"simulate", tuned.string(), "--out", (d.path() / "sim.csv").string()}, d.path());
  ASSERT_EQ(s.code, 0) << s.err;
  expect_same_rows(d.path() / "view.csv", d.path() / "sim.csv", 500);
  // and the gain matters: the scene's own Kp gives other rows
  const RunResult o = run_loopsim({"simulate", scene.string(), "--duration", "0.5", "--out", (d.path() / "orig.csv").string()}, d.path());
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(lines(d.path() / "orig.csv")[300], lines(d.path() / "sim.csv")[300]);
  if (!HasFailure()) d.remove();
}

TEST(View, SavedSceneReproducesTheWindowsRun) {
  ScratchDir d("view_save");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0}, {"set", "kp"}, {"value", 9000}},
                                        {{"at", 0}, {"set", "amplitude[2]"}, {"value", 0.03}},
                                        {{"at", 0}, {"set", "dt"}, {"value", 0.0005}},
                                        {{"at", 0}, {"set", "integrator"}, {"value", "rk4"}},
                                        {{"at", 0}, {"restart", true}},
                                        {{"at", 0}, {"save", "tuned.json"}},
                                        {{"at", 0.1}, {"key", "space"}},
                                        {{"at", 0.5}, {"quit", true}}}),
                           {"--paused", "--csv", (d.path() / "view.csv").string()});
  ASSERT_EQ(v.code, 0) << v.err;
  const json saved = read_json(d.path() / "tuned.json");
  EXPECT_EQ(saved["solver"]["dt"].get<double>(), 0.0005);
  const RunResult s = run_loopsim({"simulate", (d.path() / "tuned.json").string(), "--duration", "0.3", "--out",
                                   (d.path() / "sim.csv").string()},
                                  d.path());
  ASSERT_EQ(s.code, 0) << s.err;
  expect_same_rows(d.path() / "view.csv", d.path() / "sim.csv", 600);
  if (!HasFailure()) d.remove();
}

// A ctrl-drag on the platform: the spring moves it, and the energy balance
// E = E0 + W holds with the spring's work in W (without it W would be the
// actuators' alone, and the two runs' W would not differ).
TEST(View, PerturbationMovesThePlatformAndItsWorkIsInTheBalance) {
  ScratchDir d("view_drag");
  const fs::path scene = scene_copy(d.path(), "stewart-track", [](json& j) {
    j["actuator"]["kp"] = 2000;  // a soft hold, so that a pull shows
    j["actuator"]["kd"] = 100;
  });
  auto run = [&](bool drag, const std::string& tag) {
    json acts = json::array({{{"at", 0}, {"set", "panel"}, {"value", false}}});
    if (drag)
      acts.push_back({{"at", 0.3}, {"drag", {{"from_world", {0.0, 0.0, 1.0}}, {"by", {0, -140}}, {"ctrl", true}, {"duration", 0.6}}}});
    acts.push_back({{"at", 0.8}, {"dump", tag + ".json"}});
    acts.push_back({{"at", 0.85}, {"quit", true}});
    const RunResult r = view(d.path(), scene, acts);
    EXPECT_EQ(r.code, 0) << r.err;
    return read_json(d.path() / (tag + ".json"));
  };
  const json still = run(false, "still"), pulled = run(true, "pulled");
  EXPECT_GT(pulled["wrench_force"].get<double>(), 1.0) << "the spring pulls during the drag";
  const double dz = pulled["platform"][2].get<double>() - still["platform"][2].get<double>();
  EXPECT_GT(std::abs(dz), 2e-3) << "the platform moved by the pull";
  for (const json* j : {&still, &pulled}) {
    const double balance = (*j)["energy"].get<double>() - (*j)["e0"].get<double>() - (*j)["work"].get<double>();
    EXPECT_LT(std::abs(balance), 1e-4) << j->dump();
  }
  EXPECT_GT(std::abs(pulled["work"].get<double>() - still["work"].get<double>()), 0.05);
  if (!HasFailure()) d.remove();
}

// Wall clock: 16x real time at dt = 0.1 ms asks for 160 000 Stewart steps per
// second, several times what one core does: the viewer says so and runs slower.
TEST(View, AMachineThatCannotKeepUpIsReported) {
  ScratchDir d("view_behind");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  write_json(d.path() / "wall.json", {{"actions", json::array({{{"at", 2.0}, {"dump", "behind.json"}}, {{"at", 2.05}, {"quit", true}}})}});
  const RunResult v = run_loopsim({"view", scene.string(), "--script", (d.path() / "wall.json").string(), "--out",
                                   d.path().string(), "--speed", "16", "--dt", "0.0001"},
                                  d.path());
  ASSERT_EQ(v.code, 0) << v.err;
  const json b = read_json(d.path() / "behind.json");
  EXPECT_TRUE(b["behind"].get<bool>()) << b.dump();
  EXPECT_LT(b["rtf"].get<double>(), 12.0) << b.dump();
  EXPECT_GT(b["t"].get<double>(), 0.05) << "it still runs";
  if (!HasFailure()) d.remove();
}

// The default camera frames the mechanism where the panel (left, 12 + 370 px
// wide) and the plots (right, 440 px at 720 lines, 12 px margin) leave room.
TEST(View, TheFirstViewFramesTheMechanismBesideThePanel) {
  ScratchDir d("view_framing");
  for (const char* name : {"stewart-track", "rpr-track"}) {
    const fs::path scene = scene_copy(d.path(), name);
    const std::string dump = std::string(name) + ".json";
    const RunResult v = view(d.path(), scene, json::array({{{"at", 0.1}, {"dump", dump}}, {{"at", 0.15}, {"quit", true}}}),
                             {"--size", "1280x720"});
    ASSERT_EQ(v.code, 0) << v.err;
    const json j = read_json(d.path() / dump);
    const std::vector<double> px = j["bodies_px"].get<std::vector<double>>();
    EXPECT_GT(px[0], 12 + 370) << name << ": a body behind the panel: " << j.dump();
    EXPECT_LT(px[2], 1280 - 12 - 440) << name << ": a body behind the plots: " << j.dump();
    EXPECT_GT(px[1], 0) << name << j.dump();
    EXPECT_LT(px[3], 720) << name << j.dump();
    EXPECT_GT(px[2] - px[0], 0.3 * (1280 - 12 - 440 - 382)) << name << ": framed far too small: " << j.dump();
  }
  if (!HasFailure()) d.remove();
}

// Choosing "manual" starts its sliders at the static holding efforts: the
// Stewart platform at rest at home stays there (at zero efforts it falls
// 0.35 m onto a stroke end in 0.26 s), and under the reference's equal legs the six
// efforts are equal and carry the weight (their sum exceeds m g / 6: the
// legs lean).
TEST(View, ManualEffortsStartAtTheStaticHoldingEfforts) {
  ScratchDir d("view_manual");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0}, {"dump", "a.json"}},
                                        {{"at", 0}, {"set", "law"}, {"value", "manual"}},
                                        {{"at", 1.0}, {"dump", "b.json"}},
                                        {{"at", 1.05}, {"quit", true}}}));
  ASSERT_EQ(v.code, 0) << v.err;
  const json a = read_json(d.path() / "a.json"), b = read_json(d.path() / "b.json");
  ASSERT_NEAR(b["t"].get<double>(), 1.0, 0.02);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(b["platform"][i].get<double>(), a["platform"][i].get<double>(), 1e-9) << b.dump();
  const std::vector<double> tau = b["tau"].get<std::vector<double>>();
  ASSERT_EQ(tau.size(), 6u);
  for (double t : tau) {
    EXPECT_GT(t, 1.0) << b.dump();
    EXPECT_NEAR(t, tau[0], 1e-9 * std::abs(tau[0])) << b.dump();
  }
  if (!HasFailure()) d.remove();
}

TEST(View, DivergenceStopsTheSimulationNotTheWindow) {
  ScratchDir d("view_stop");
  const fs::path scene = scene_copy(d.path(), "stewart-track");
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0.2}, {"set", "kp"}, {"value", 1e17}},
                                        {{"at", 0.4}, {"dump", "stopped.json"}},
                                        {{"at", 0.5}, {"set", "kp"}, {"value", 20000}},
                                        {{"at", 0.5}, {"key", "backspace"}},
                                        {{"at", 0.9}, {"dump", "again.json"}},
                                        {{"at", 0.95}, {"quit", true}}}));
  EXPECT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.err.find("simulation stopped"), std::string::npos) << v.err;
  const json s = read_json(d.path() / "stopped.json"), a = read_json(d.path() / "again.json");
  EXPECT_TRUE(s["stopped"].get<bool>());
  EXPECT_LT(s["t"].get<double>(), 0.25);
  EXPECT_FALSE(a["stopped"].get<bool>());
  EXPECT_NEAR(a["t"].get<double>(), 0.4, 0.02) << "reset starts again at t = 0";
  if (!HasFailure()) d.remove();
}

// --- graph scenes (the general path) ------------------------------------------

// The CSV column `name` of the last row of `path` (simulate's graph columns).
double last_value(const fs::path& path, const std::string& name) {
  const std::vector<std::string> rows = lines(path);
  EXPECT_GE(rows.size(), 2u) << path;
  if (rows.size() < 2) return NAN;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream in(l);
    for (std::string c; std::getline(in, c, ',');) out.push_back(c);
    return out;
  };
  const std::vector<std::string> head = split(rows.front()), last = split(rows.back());
  for (size_t i = 0; i < head.size() && i < last.size(); ++i)
    if (head[i] == name) return std::stod(last[i]);
  ADD_FAILURE() << "no column " << name << " in " << path;
  return NAN;
}

// four-bar-swing under a pd law on its crank (the scene's own law is none)
void four_bar_pd(json& j, double kp) {
  j["actuator"] = {{"law", "pd"}, {"kp", kp}, {"kd", 0.05},
                   {"reference", {{"offset", "home"}, {"amplitude", {{"crank.pin", 0.6}}}, {"frequency", 1.0}}}};
}

// Pixels of the window right of the panel, left of where a plot would be,
// below the status box, that differ from the backdrop's colour in their row
// (its first pixel there): the mechanism's.
long mechanism_pixels(const render::Image& im) {
  long n = 0;
  const int x0 = 400, x1 = std::min(im.width, 900), y0 = 120, y1 = im.height - 40;
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* ref = &im.rgb[(static_cast<size_t>(y) * im.width + x0) * 3];
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = &im.rgb[(static_cast<size_t>(y) * im.width + x) * 3];
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(p[c]) - int(ref[c])));
      if (d > 40) ++n;
    }
  }
  return n;
}

// The window on a graph scene steps as simulate does: at t = 0.5 s its energy
// is simulate's of the same steps; the screenshot shows the mechanism.
TEST(View, AGraphSceneRunsAsSimulateAndIsDrawn) {
  ScratchDir d("view_graph");
  const fs::path scene = scene_copy(d.path(), "four-bar-swing");
  const RunResult v = view(d.path(), scene,
                           json::array({{{"at", 0}, {"screenshot", "start.png"}},
                                        {{"at", 0.5}, {"dump", "state.json"}},
                                        {{"at", 0.5}, {"screenshot", "graph.png"}},
                                        {{"at", 0.55}, {"quit", true}}}));
  ASSERT_EQ(v.code, 0) << v.err;
  const json st = read_json(d.path() / "state.json");
  EXPECT_NEAR(st["t"].get<double>(), 0.5, 1e-12) << st.dump();
  EXPECT_EQ(st["steps"].get<long>(), 500) << st.dump();
  EXPECT_FALSE(st["stopped"].get<bool>());
  const RunResult s = run_loopsim({"simulate", scene.string(), "--duration", "0.5", "--out",
                                   (d.path() / "sim.csv").string()}, d.path());
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NEAR(last_value(d.path() / "sim.csv", "t"), 0.5, 1e-12);
  EXPECT_NEAR(st["energy"].get<double>(), last_value(d.path() / "sim.csv", "energy"), 1e-9) << st.dump();
  EXPECT_NEAR(st["e0"].get<double>(), st["energy"].get<double>(), 1e-3) << "no effort: the energy is kept";
  EXPECT_LT(st["closure"].get<double>(), 1e-8);
  const render::Image shot = render::read_png((d.path() / "graph.png").string());
  const render::Image start = render::read_png((d.path() / "start.png").string());
  ASSERT_EQ(shot.width, 1280);
  ASSERT_EQ(shot.height, 720);
  EXPECT_GT(mechanism_pixels(shot), 2000) << "no mechanism right of the panel";
  EXPECT_GT(render::compare_images(start, shot, kThreshold).differing, 500) << "the mechanism did not move";
  const std::vector<double> px = st["bodies_px"].get<std::vector<double>>();
  EXPECT_GT(px[0], 12 + 370) << "a body behind the panel: " << st.dump();
  EXPECT_LT(px[2], 1280) << st.dump();
  if (!HasFailure()) d.remove();
}

// A pd law's Kp set from the script changes the motion, and the window's run
// with it is simulate's run of the scene with that Kp.
TEST(View, AGraphScenesKpTunedInTheWindowChangesTheMotion) {
  ScratchDir d("view_graph_kp");
  const fs::path scene = scene_copy(d.path(), "four-bar-swing", [](json& j) { four_bar_pd(j, 0.5); });
  auto run = [&](const std::string& tag, bool tuned) {
    json acts = json::array();
    if (tuned) acts.push_back({{"at", 0}, {"set", "kp"}, {"value", 8.0}});
    acts.push_back({{"at", 0.5}, {"dump", tag + ".json"}});
    acts.push_back({{"at", 0.55}, {"quit", true}});
    const RunResult r = view(d.path(), scene, acts);
    EXPECT_EQ(r.code, 0) << r.err;
    return read_json(d.path() / (tag + ".json"));
  };
  const json plain = run("plain", false), tuned = run("tuned", true);
  ASSERT_EQ(plain["q"].size(), tuned["q"].size());
  double dq = 0;
  for (size_t i = 0; i < plain["q"].size(); ++i)
    dq = std::max(dq, std::abs(plain["q"][i].get<double>() - tuned["q"][i].get<double>()));
  EXPECT_GT(dq, 1e-3) << "Kp did not change the motion";
  EXPECT_NE(plain["tau"][0].get<double>(), tuned["tau"][0].get<double>());
  const fs::path with = scene_copy(d.path(), "four-bar-swing", [](json& j) { four_bar_pd(j, 8.0); }, "kp8");
  const RunResult s = run_loopsim({"simulate", with.string(), "--duration", "0.5", "--out",
                                   (d.path() / "kp8.csv").string()}, d.path());
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_NEAR(tuned["energy"].get<double>(), last_value(d.path() / "kp8.csv", "energy"), 1e-9);
  EXPECT_NEAR(tuned["work"].get<double>(), last_value(d.path() / "kp8.csv", "work"), 1e-9);
  if (!HasFailure()) d.remove();
}

// A chain scene's flags and the script's chain fields: one line, exit 2, before a window.
TEST(View, AGraphSceneRefusesTheChainOnlyFlagsAndFields) {
  ScratchDir d("view_graph_bad");
  const fs::path scene = scene_copy(d.path(), "four-bar-swing");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--method", "ictm"}, "--method"},       {{"--projection", "off"}, "--projection"},
      {{"--compare-ode"}, "--compare-ode"},     {{"--integrator", "euler"}, "--integrator"},
      {{"--csv", "x.csv"}, "--csv"},
  };
  for (const auto& [flags, name] : cases) {
    std::vector<std::string> args{"view", scene.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    const RunResult r = run_loopsim(args, d.path(), nullptr, [] { unsetenv("DISPLAY"); });
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("loopsim: error: " + name, 0), 0u) << r.err;
  }
  for (const json& action : {json{{"at", 0}, {"set", "method"}, {"value", "ictm"}}, json{{"at", 0}, {"save", "x.json"}}}) {
    const std::string field = action.contains("set") ? "actions[0].set" : "actions[0].save";
    expect_script_refused(d.path(), scene, frames_script(60, json::array({action})).dump(), field);
  }
  if (!HasFailure()) d.remove();
}

}  // namespace
}  // namespace loopsim::test
