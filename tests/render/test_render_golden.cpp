// Visual regression tests: fixed states of both mechanisms rendered off-screen
// and compared with the golden PNGs in tests/golden/.
//
// Tolerance, two bounds that must both hold: (kThreshold, kMaxFraction) at
// most 0.02% of the pixels (15 of 320x240) differ in a channel by more than 24
// of 255, and (kFineThreshold, kMaxFineFraction) at most 0.2% of the pixels
// (154 of 320x240) differ by more than 6. The first alone lets a colour shift
// of 13/255 pass; the second catches it, over the whole picture and over the
// mechanism alone (12156 pixels) (ComparisonFailsOnColourShift*). Softpipe
// against the goldens, by more than 6: 13 (Stewart, 0.017%), 8 (shoulder),
// 36 (overlay, 0.007%) and 99 pixels (ghost, 0.13%); llvmpipe run to run: 0. llvmpipe is deterministic, so on
// the machine that made the goldens nothing differs. Measured when the
// goldens were made (Mesa 22.3.6): Mesa's other rasteriser, softpipe
// (GALLIUM_DRIVER=softpipe), differs from them in 4 (Stewart), 2 (shoulder)
// and 25 of 518400 (overlay, 0.005%) pixels, which the bound admits (the
// softpipe figures are those of the goldens before the example mechanisms
// and the tessellation from projected size were added); an actuator moved by
// 1 cm or a base joint turned by 2 degrees changes ~1370 and ~1300 pixels, a
// changed joint colour ~240, and one missing spherical joint (the smallest
// part) ~52: all at least 3x the bound (the ComparisonFailsOn* tests).
//
// On a mismatch the actual frame and a difference image (differing pixels red)
// are written to render_failures/ in the test's working directory and named in
// the failure message. scripts/regen-goldens rewrites the goldens by running
// this executable with --regenerate-goldens; nothing else ever does. The
// environment variable LOOPSIM_REGEN_GOLDENS of earlier versions regenerates
// nothing: set in a plain run (ctest), it makes the run fail, so that a
// stray variable can neither rewrite the goldens nor skip the must-fail tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "fixtures.hpp"
#include "render/backends/frame_renderer.hpp"
#include "render/output/image.hpp"
#include "sim/algorithm/graph_kinematics.hpp"
#include "sim/io/graph_scene.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_simulator.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::render {
namespace {

namespace fs = std::filesystem;

// Mesa's shader cache stays out of ~/.cache (scripts/test sets it too).
const int kNoShaderCache = setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);

constexpr int kThreshold = 24;          // per channel, of 255
constexpr double kMaxFraction = 2e-4;   // of all pixels
constexpr int kFineThreshold = 6;       // per channel, of 255
constexpr double kMaxFineFraction = 2e-3;  // of all pixels
constexpr int kWidth = 320, kHeight = 240;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The scene with its actuated joints moved by `offset` from home (assembled by
// continuation: a fixed state, no integration).
struct State {
  Scene scene;
  std::unique_ptr<Simulation> sim;
  Snapshot snap;
};

std::unique_ptr<State> state(const std::string& name, const std::vector<double>& offset) {
  auto st = std::make_unique<State>();
  st->scene = test::scene(name);
  {
    auto home = make_simulation(st->scene);
    Snapshot s;
    home->observe(s);
    st->scene.initial.actuated_positions = s.q_a;
    for (size_t i = 0; i < offset.size(); ++i) st->scene.initial.actuated_positions[i] += offset[i];
  }
  st->sim = make_simulation(st->scene);
  st->sim->observe(st->snap);
  return st;
}

const std::vector<double> kStewartPose = {0.04, -0.03, 0.05, -0.02, 0.03, -0.04};  // m
const std::vector<double> kShoulderPose = {0.15, -0.10, 0.20};                       // rad

// A camera pinned here, not taken from the scene files, so that editing a
// scene's look does not touch the goldens.
CameraSettings test_camera(bool planar) {
  CameraSettings c;
  if (planar) {
    c.target = Eigen::Vector3d(0.0, 0.0, 0.0);
    c.distance = 1.7;
    c.azimuth_deg = 12.0;
    c.elevation_deg = 10.0;
  } else {
    c.target = Eigen::Vector3d(0.0, 0.0, 0.5);
    c.distance = 3.4;
    c.azimuth_deg = -55.0;
    c.elevation_deg = 20.0;
  }
  c.fov_deg = 40.0;
  return c;
}

std::unique_ptr<FrameRenderer> renderer(const State& st, int w, int h, bool overlay, const RenderSettings& rs = {}) {
  FrameOptions o;
  o.width = w;
  o.height = h;
  o.overlay = overlay;
  o.font = OverlayFont::Embedded;  // no dependence on installed fonts
  const MechanismView probe(st.sim->scene().mechanism);
  return std::make_unique<FrameRenderer>(st.sim->scene().mechanism, rs,
                                         make_camera(probe, test_camera(probe.planar())), o);
}

Image frame(FrameRenderer& r, const Snapshot& s, const std::function<void(std::vector<DrawItem>&)>& edit = {}) {
  std::vector<DrawItem> items;
  r.view().build(s, items);
  if (edit) edit(items);
  r.render_items(items);
  return r.image();
}

std::string golden_path(const std::string& name) { return std::string(LOOPSIM_GOLDEN_DIR) + "/" + name + ".png"; }

// Set by --regenerate-goldens on the command line (main() below), which only
// scripts/regen-goldens passes; ctest never does.
bool g_regenerate = false;
bool regenerating() { return g_regenerate; }

// Both bounds of the comparison.
struct GoldenDiff {
  ImageDiff coarse;  // channels differing by more than kThreshold
  ImageDiff fine;    // channels differing by more than kFineThreshold
  bool matches() const {
    return coarse.same_size && coarse.fraction <= kMaxFraction && fine.fraction <= kMaxFineFraction;
  }
};
GoldenDiff compare_with_golden(const Image& golden, const Image& actual) {
  return {compare_images(golden, actual, kThreshold), compare_images(golden, actual, kFineThreshold)};
}

// Compares with the golden; writes actual and diff images on a mismatch.
::testing::AssertionResult matches_golden(const std::string& name, const Image& actual) {
  if (regenerating()) {
    write_png(golden_path(name), actual);
    return ::testing::AssertionSuccess() << "regenerated " << golden_path(name);
  }
  const Image golden = read_png(golden_path(name));
  const GoldenDiff g = compare_with_golden(golden, actual);
  const ImageDiff& d = g.coarse;
  std::printf("%s: %ld pixels differ by more than %d (%.4f%%, bound %.4f%%), %ld by more than %d (%.4f%%, bound "
              "%.4f%%), largest difference %d\n",
              name.c_str(), d.differing, kThreshold, 100.0 * d.fraction, 100.0 * kMaxFraction, g.fine.differing,
              kFineThreshold, 100.0 * g.fine.fraction, 100.0 * kMaxFineFraction, d.max_delta);
  if (g.matches()) return ::testing::AssertionSuccess();
  fs::create_directories("render_failures");
  const std::string a = fs::absolute("render_failures/" + name + "_actual.png").string();
  const std::string f = fs::absolute("render_failures/" + name + "_diff.png").string();
  write_png(a, actual);
  if (d.same_size) write_png(f, d.fraction > kMaxFraction ? d.diff : g.fine.diff);
  return ::testing::AssertionFailure() << name << ": " << d.differing << " pixels (" << 100.0 * d.fraction
                                       << "%) differ by more than " << kThreshold << " (bound " << 100.0 * kMaxFraction
                                       << "%), " << g.fine.differing << " (" << 100.0 * g.fine.fraction
                                       << "%) by more than " << kFineThreshold << " (bound "
                                       << 100.0 * kMaxFineFraction << "%), largest difference " << d.max_delta
                                       << "; actual: " << a << ", difference: " << f;
}

// How far an image is from the golden (for the must-fail tests).
ImageDiff against_golden(const std::string& name, const Image& actual) {
  return compare_images(read_png(golden_path(name)), actual, kThreshold);
}

// A stray LOOPSIM_REGEN_GOLDENS (the variable earlier versions regenerated
// with) must not pass for a test run: goldens are rewritten by
// scripts/regen-goldens only.
TEST(RenderGolden, RegenerationVariableIsNotSetInATestRun) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens (scripts/regen-goldens)";
  EXPECT_EQ(std::getenv("LOOPSIM_REGEN_GOLDENS"), nullptr)
      << "LOOPSIM_REGEN_GOLDENS is set: it regenerates nothing and fails the test run; regenerate the goldens with "
         "scripts/regen-goldens";
}

// ---------------------------------------------------------------------------

TEST(RenderGolden, StewartPlatformMatchesGolden) {
  auto st = state(test::stewart, kStewartPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  EXPECT_TRUE(matches_golden("stewart", frame(*r, st->snap)));
}

TEST(RenderGolden, PlanarShoulderMatchesGolden) {
  auto st = state(test::shoulder, kShoulderPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  EXPECT_TRUE(matches_golden("shoulder", frame(*r, st->snap)));
}

// The overlay with fixed plot data and a fixed status line (no timings).
TEST(RenderGolden, OverlayPlotsMatchGolden) {
  auto st = state(test::stewart, kStewartPose);
  RenderSettings rs;
  for (PlotQuantity q : {PlotQuantity::Effort, PlotQuantity::Closure})
    rs.plots.push_back({q, PlotCorner::TopRight, 2.0});
  auto r = renderer(*st, 960, 540, true, rs);
  PlotHistory history(st->sim->scene(), rs.plots);
  Snapshot s = st->snap;
  for (int k = 0; k <= 90; ++k) {
    s.t = k / 30.0;
    for (size_t i = 0; i < s.tau_a.size(); ++i) s.tau_a[i] = 40.0 * std::sin(2.0 * s.t + i) + 10.0 * i;
    s.closure_pos = 1e-14 * (1.0 + 0.5 * std::sin(7.0 * s.t));
    history.record(s);
  }
  OverlayFrame ov;
  ov.title = "stewart-track  -  stewart-platform";
  ov.status = "t = 3.000 s   ictm / rk4   dt = 1 ms   12345 ns/step";
  ov.plots = &history;
  r->render(st->snap, &ov);
  EXPECT_TRUE(matches_golden("stewart_overlay", r->image()));
}

// The example mechanisms of assets/ (not the references: a planar 3-RPR, a
// 6-PUS hexapod on rails, with visuals of their own in their files) at a
// fixed state, framed by the default camera as `loopsim render` frames a
// scene without a camera (here the box of that state, in the whole frame).
Image example_frame(const State& st, int w, int h) {
  FrameOptions o;
  o.width = w;
  o.height = h;
  o.overlay = false;
  const MechanismView probe(st.sim->scene().mechanism);
  std::vector<DrawItem> items;
  probe.build(st.snap, items);
  Eigen::AlignedBox3d box;
  extend_bounds(probe, items, box, view_basis(make_camera(probe, CameraSettings{})));
  const Camera cam = frame_bounds(probe, CameraSettings{}, box, free_area(RenderSettings{}, w, h, false), w, h);
  FrameRenderer r(st.sim->scene().mechanism, RenderSettings{}, cam, o);
  r.render(st.snap);
  return r.image();
}

TEST(RenderGolden, Planar3RprMatchesGolden) {
  auto st = state("rpr-track", {0.04, -0.03, 0.05});
  EXPECT_TRUE(matches_golden("rpr", example_frame(*st, kWidth, kHeight)));
}

TEST(RenderGolden, Hexapod6PusMatchesGolden) {
  auto st = state("hexapod-track", {0.06, -0.04, 0.05, -0.02, 0.08, -0.05});
  EXPECT_TRUE(matches_golden("hexapod", example_frame(*st, kWidth, kHeight)));
}

// The graph examples (assets/mechanisms/four_bar.json, five_bar.json) at a
// fixed instant of their swing scenes, `steps` steps in, framed as
// example_frame frames a chain mechanism; `turn` (rad) is added to the first
// actuated joint and the loops closed again (the must-fail tests).
struct GraphFrame {
  GraphScene scene;
  Eigen::VectorXd q;
};
GraphFrame graph_state(const std::string& name, long steps, double turn = 0.0) {
  GraphFrame st{load_graph_scene(test::scene_path(name)), {}};
  const GraphMechanism& g = st.scene.mechanism.mechanism;
  GraphSimulator sim(g, st.scene.gravity, st.scene.dt, st.scene.mechanism.home, {}, st.scene.mechanism.home_targets);
  std::vector<std::pair<int, double>> given;
  for (const auto& [joint, rate] : st.scene.initial_rates)
    for (int j = 0; j < g.coordinates(); ++j)
      if (g.joints[j].name == joint) given.emplace_back(j, rate);
  sim.set_joint_rates(given);
  GraphEfforts law(g, st.scene.law, sim.q(), sim.data().dof);
  for (long k = 0; k < steps; ++k) sim.step(law.evaluate(sim));
  st.q = sim.q();
  if (turn != 0.0) {
    for (int j = 0; j < g.coordinates(); ++j)
      if (g.joints[j].actuated) {
        st.q[j] += turn;
        break;
      }
    st.q = GraphSimulator(g, st.scene.gravity, st.scene.dt, st.q).q();  // closed again, the actuated joint held
  }
  return st;
}

Image graph_frame(const GraphFrame& st, int w, int h, const OverlayFrame* overlay = nullptr) {
  const GraphMechanism& g = st.scene.mechanism.mechanism;
  FrameOptions o;
  o.width = w;
  o.height = h;
  o.overlay = overlay != nullptr;
  o.font = OverlayFont::Embedded;
  const GraphView probe(g, st.q);
  GraphData d = make_graph_data(g);
  graph_positions(g, d, st.q);
  std::vector<DrawItem> items;
  probe.build(d, items);
  Eigen::AlignedBox3d box;
  extend_bounds(probe, items, box, view_basis(make_camera(probe, CameraSettings{})));
  const Camera cam = frame_bounds(probe, CameraSettings{}, box, free_area(RenderSettings{}, w, h, o.overlay), w, h);
  FrameRenderer r(g, st.q, RenderSettings{}, cam, o);
  r.render_items(items, overlay);
  return r.image();
}

constexpr long kFourBarSteps = 300, kFiveBarSteps = 100;  // 0.3 s and 0.1 s into the swings

TEST(RenderGolden, FourBarMatchesGolden) {
  EXPECT_TRUE(matches_golden("four_bar", graph_frame(graph_state("four-bar-swing", kFourBarSteps), kWidth, kHeight)));
}

TEST(RenderGolden, FiveBarMatchesGolden) {
  EXPECT_TRUE(matches_golden("five_bar", graph_frame(graph_state("five-bar-swing", kFiveBarSteps), kWidth, kHeight)));
}

// Five of the spatial and planar examples, 0.2 s into their scenes (the
// knee leg's frame is not a golden: its knee pin is drawn far thicker than
// its links).
TEST(RenderGolden, TheGraphExamplesMatchTheirGoldens) {
  for (const auto& [golden, scene] : {std::pair<const char*, const char*>{"delta", "delta-sway"},
                                      {"ruu", "ruu-sway"},
                                      {"hexapod_rss", "hexapod-rss-sway"},
                                      {"t3_arm", "t3-arm-turn"},
                                      {"rrr_redundant", "rrr-redundant-track"},
                                      {"knee_leg", "knee-leg-swing"}}) {
    SCOPED_TRACE(scene);
    EXPECT_TRUE(matches_golden(golden, graph_frame(graph_state(scene, 200), kWidth, kHeight)));
  }
}

// The overlay of a graph scene: the status line and the joint key (revolute,
// the crank's orange), a fixed status line.
TEST(RenderGolden, FourBarOverlayMatchesGolden) {
  OverlayFrame ov;
  ov.title = "four-bar-swing  -  crank-rocker";
  ov.status = "t = 0.300 s   general path / rk4   dt = 1 ms   12345 ns/step";
  EXPECT_TRUE(matches_golden("four_bar_overlay",
                             graph_frame(graph_state("four-bar-swing", kFourBarSteps), 640, 360, &ov)));
}

// render --compare-ode: a second state of the mechanism (standing in for the
// ODE world, so that the golden does not depend on ODE) as the ghost.
const std::vector<double> kGhostPose = {0.10, 0.02, -0.06, 0.08, 0.00, -0.05};  // m

TEST(RenderGolden, OdeGhostMatchesGolden) {
  auto st = state(test::stewart, kStewartPose);
  auto ghost = state(test::stewart, kGhostPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  r->render(st->snap, nullptr, &ghost->snap);
  EXPECT_TRUE(matches_golden("stewart_ghost", r->image()));
}

// Pixels where the scene without its moving parts shows (the background) but a
// frame with the ghost differs from the frame without it: the ghost outside the
// solid mechanism. Violet there: blue above green by how much, on average.
struct GhostPixels {
  long outside = 0;
  double blue_over_green = 0.0;
};
GhostPixels ghost_outside(const Image& background, const Image& solid, const Image& with_ghost) {
  GhostPixels g;
  for (size_t i = 0; i + 2 < solid.rgb.size(); i += 3) {
    bool is_background = true, changed = false;
    for (int c = 0; c < 3; ++c) {
      is_background &= std::abs(int(background.rgb[i + c]) - int(solid.rgb[i + c])) <= 4;
      changed |= std::abs(int(with_ghost.rgb[i + c]) - int(solid.rgb[i + c])) > 24;
    }
    if (!is_background || !changed) continue;
    ++g.outside;
    g.blue_over_green += int(with_ghost.rgb[i + 2]) - int(with_ghost.rgb[i + 1]);
  }
  if (g.outside > 0) g.blue_over_green /= g.outside;
  return g;
}

// A ghost that coincides with the mechanism is only a thin translucent sheath
// around it; a displaced one shows, violet, where the other world is. The
// real ODE world at the start coincides to 1e-12 m (test_ode_world), so this
// is what --compare-ode shows at t = 0.
TEST(RenderGolden, GhostShowsWhereTheOtherWorldIs) {
  auto st = state(test::stewart, kStewartPose);
  auto other = state(test::stewart, kGhostPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  const Image background = frame(*r, st->snap, [](std::vector<DrawItem>& items) {
    items.erase(std::remove_if(items.begin(), items.end(), [](const DrawItem& it) { return !it.fixed && it.shape != Shape::Base; }),
                items.end());
  });
  const Image solid = frame(*r, st->snap);
  r->render(st->snap, nullptr, &st->snap);
  const Image same = r->image();
  r->render(st->snap, nullptr, &other->snap);
  const Image moved = r->image();
  const GhostPixels g_same = ghost_outside(background, solid, same), g_moved = ghost_outside(background, solid, moved);
  std::printf("ghost pixels outside the mechanism: coincident %ld, displaced %ld (blue - green %.0f)\n", g_same.outside,
              g_moved.outside, g_moved.blue_over_green);
  EXPECT_GT(g_same.outside, 0) << "the sheath of a coincident ghost is visible";
  EXPECT_GT(g_moved.outside, 3 * g_same.outside);
  EXPECT_GT(g_moved.blue_over_green, 20.0) << "the ghost is violet";
  const ImageDiff inside = compare_images(solid, same, 24);
  EXPECT_LT(inside.fraction, 0.5) << "the ghost tints the mechanism, it does not replace the frame";
}

TEST(RenderGolden, SameStateGivesIdenticalPixels) {
  auto st = state(test::stewart, kStewartPose);
  auto other = state(test::stewart, {0.0, 0.02, 0.0, 0.0, -0.02, 0.0});
  auto r = renderer(*st, kWidth, kHeight, false);
  const Image a = frame(*r, st->snap);
  const Image b = frame(*r, other->snap);  // something else in between
  const Image c = frame(*r, st->snap);
  ASSERT_EQ(a.rgb.size(), c.rgb.size());
  EXPECT_EQ(0, std::memcmp(a.rgb.data(), c.rgb.data(), a.rgb.size()));
  EXPECT_NE(0, std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size()));
}

// The comparison can fail: these must not match the goldens.

// An image that must differ from golden `name` by more than twice the bound.
void expect_rejected(const std::string& name, const Image& im) {
  const ImageDiff d = against_golden(name, im);
  std::printf("%ld pixels differ (%.4f%%)\n", d.differing, 100.0 * d.fraction);
  EXPECT_GT(d.fraction, 2 * kMaxFraction) << d.differing << " pixels differ";
}

// A colour shift of 13/255 stays below the per-channel threshold of 24, so it
// is the second bound that must see it: over the whole picture, and over the
// mechanism alone (the pixels that change when its moving parts are drawn).
Image shifted(const Image& im, int by, const std::vector<bool>& where) {
  Image out = im;
  for (size_t p = 0; p < where.size(); ++p)
    if (where[p])
      for (int c = 0; c < 3; ++c) {
        const int v = out.rgb[3 * p + c];
        out.rgb[3 * p + c] = static_cast<std::uint8_t>(v + by <= 255 ? v + by : v - by);  // always |by| away
      }
  return out;
}

void expect_shift_rejected(const std::string& name, const Image& golden, const std::vector<bool>& where) {
  long n = 0;
  for (bool b : where) n += b;
  const Image im = shifted(golden, 13, where);
  const GoldenDiff g = compare_with_golden(golden, im);
  std::printf("%s shifted by 13/255 on %ld pixels: %ld differ by more than %d, %ld by more than %d\n", name.c_str(), n,
              g.coarse.differing, kThreshold, g.fine.differing, kFineThreshold);
  EXPECT_EQ(g.coarse.max_delta, 13);
  EXPECT_FALSE(g.matches()) << name << ": a colour shift of 13/255 on " << n << " pixels passes";
  EXPECT_GT(g.fine.fraction, 2 * kMaxFineFraction) << name;
}

TEST(RenderGolden, ComparisonFailsOnColourShiftOfTheWholePicture) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  for (const char* name : {"stewart", "shoulder", "stewart_overlay", "rpr", "hexapod", "four_bar", "five_bar",
                           "four_bar_overlay"}) {
    const Image golden = read_png(golden_path(name));
    expect_shift_rejected(name, golden, std::vector<bool>(golden.rgb.size() / 3, true));
  }
}

TEST(RenderGolden, ComparisonFailsOnColourShiftOfTheMechanism) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  auto st = state(test::stewart, kStewartPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  const Image solid = frame(*r, st->snap);
  const Image background = frame(*r, st->snap, [](std::vector<DrawItem>& items) {
    items.erase(std::remove_if(items.begin(), items.end(), [](const DrawItem& it) { return !it.fixed && it.shape != Shape::Base; }),
                items.end());
  });
  const ImageDiff parts = compare_images(background, solid, 0);
  std::vector<bool> where(solid.rgb.size() / 3);
  for (size_t p = 0; p < where.size(); ++p) where[p] = parts.diff.rgb[3 * p] == 255 && parts.diff.rgb[3 * p + 1] == 0;
  expect_shift_rejected("stewart mechanism", read_png(golden_path("stewart")), where);
}

TEST(RenderGolden, ComparisonFailsOnActuatorMovedOneCentimetre) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  std::vector<double> moved = kStewartPose;
  moved[0] += 0.01;
  auto st = state(test::stewart, moved);
  auto r = renderer(*st, kWidth, kHeight, false);
  expect_rejected("stewart", frame(*r, st->snap));
}

TEST(RenderGolden, ComparisonFailsOnActuatedJointTurnedTwoDegrees) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  std::vector<double> moved = kShoulderPose;
  moved[0] += 2.0 * kDeg;
  auto st = state(test::shoulder, moved);
  auto r = renderer(*st, kWidth, kHeight, false);
  expect_rejected("shoulder", frame(*r, st->snap));
}

TEST(RenderGolden, ComparisonFailsOnCrankTurnedTwoDegrees) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  expect_rejected("four_bar", graph_frame(graph_state("four-bar-swing", kFourBarSteps, 2.0 * kDeg), kWidth, kHeight));
  expect_rejected("five_bar", graph_frame(graph_state("five-bar-swing", kFiveBarSteps, 2.0 * kDeg), kWidth, kHeight));
}

TEST(RenderGolden, ComparisonFailsOnMissingJoint) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  auto st = state(test::stewart, kStewartPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  const Image im = frame(*r, st->snap, [](std::vector<DrawItem>& items) {
    for (auto it = items.begin(); it != items.end(); ++it)
      if (it->shape == Shape::Sphere) {  // the first spherical joint
        items.erase(it);
        return;
      }
  });
  expect_rejected("stewart", im);
}

TEST(RenderGolden, ComparisonFailsOnChangedColour) {
  if (regenerating()) GTEST_SKIP() << "regenerating goldens";
  auto st = state(test::stewart, kStewartPose);
  auto r = renderer(*st, kWidth, kHeight, false);
  const Image im = frame(*r, st->snap, [](std::vector<DrawItem>& items) {
    for (DrawItem& it : items)
      if (it.material == Material::Actuated) {  // the first actuator collar drawn as a passive joint
        it.material = Material::Joint;
        return;
      }
  });
  expect_rejected("stewart", im);
}

}  // namespace
}  // namespace loopsim::render

// scripts/regen-goldens runs `test_render_golden --regenerate-goldens`.
int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--regenerate-goldens") {
      loopsim::render::g_regenerate = true;
    } else {
      std::fprintf(stderr, "test_render_golden: unknown argument '%s' (--regenerate-goldens, or gtest's flags)\n",
                   argv[i]);
      return 2;
    }
  }
  return RUN_ALL_TESTS();
}
