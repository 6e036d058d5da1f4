// The optional "visual" of a mechanism file (sim/model/mechanism.hpp) and the
// defaults for mechanisms without one (render/gl/mechanism_view.hpp): bad visual
// fields are refused naming the file and the field; the example mechanisms
// (assets: a planar 3-RPR, a 6-PUS hexapod) get rails, carriages and joint
// symbols sized from their neighbouring links; the default camera frames a
// box in the part of the frame the plots leave free (render/gl/camera.hpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "fixtures.hpp"
#include "render/gl/camera.hpp"
#include "render/gl/mechanism_view.hpp"
#include "run_loopsim.hpp"
#include "sim/model/error.hpp"
#include "sim/io/mechanism_io.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::render {
namespace {

namespace fs = std::filesystem;

const char* kRpr = "rpr-track";
const char* kHexapod = "hexapod-track";

Snapshot home_snapshot(const Scene& scene) {
  auto sim = make_simulation(scene);
  Snapshot s;
  sim->observe(s);
  return s;
}

std::vector<DrawItem> home_items(const Scene& scene, const MechanismView& view) {
  std::vector<DrawItem> items;
  view.build(home_snapshot(scene), items);
  return items;
}

Eigen::Vector3d column(const DrawItem& it, int c) { return it.model.col(c).head<3>().cast<double>(); }

// [SECTION] reading ------------------------------------------------------------------

class VisualFields : public ::testing::Test {
 protected:
  test::ScratchDir scratch{"loopsim_visual"};
  void TearDown() override {
    if (!HasFailure()) scratch.remove();
  }
  static nlohmann::json asset(const std::string& rel) {
    return nlohmann::json::parse(test::slurp(std::string(LOOPSIM_ASSETS) + "/mechanisms/" + rel));
  }
  // The mechanism file `rel` with `edit` applied, written to the scratch directory.
  std::string edited(const std::string& rel, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = asset(rel);
    edit(j);
    const std::string path = (scratch.path() / rel).string();
    std::ofstream(path) << j.dump(1);
    return path;
  }
  // load_mechanism refuses it with a message naming the file and the field.
  void expect_refused(const std::string& rel, const std::function<void(nlohmann::json&)>& edit,
                      const std::string& field) {
    const std::string path = edited(rel, edit);
    try {
      load_mechanism(path);
      ADD_FAILURE() << field << ": accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("'" + field), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
};

TEST_F(VisualFields, ExamplesReadTheirVisuals) {
  const MechanismDesc pus = load_mechanism(std::string(LOOPSIM_ASSETS) + "/mechanisms/hexapod_6pus.json");
  const Visual& carriage = pus.chains[0].bodies[0].visual;
  EXPECT_EQ(carriage.shape, VisualShape::Box);
  ASSERT_TRUE(carriage.size.has_value());
  EXPECT_NEAR(carriage.size->z(), 0.1, 1e-12);
  ASSERT_TRUE(carriage.origin.has_value());
  EXPECT_NEAR(carriage.origin->p.z(), -0.065, 1e-12);
  EXPECT_FALSE(pus.chains[0].joints[0].rail.shown.has_value());  // the default: shown, on the base
  const MechanismDesc rpr = load_mechanism(std::string(LOOPSIM_ASSETS) + "/mechanisms/planar_3rpr.json");
  EXPECT_EQ(rpr.chains[1].bodies[0].visual.shape, VisualShape::Cylinder);
  ASSERT_TRUE(rpr.platform.visual.colour.has_value());
  EXPECT_EQ(rpr.platform.visual.shape, VisualShape::Default);
}

TEST_F(VisualFields, BadFieldsNameTheFileAndTheField) {
  const std::string body = "chains[0].bodies[0].visual", joint = "chains[0].joints[0].visual";
  auto body_visual = [](nlohmann::json v) {
    return [v](nlohmann::json& m) { m["chains"][0]["bodies"][0]["visual"] = v; };
  };
  auto joint_visual = [](int j, nlohmann::json v) {
    return [j, v](nlohmann::json& m) { m["chains"][0]["joints"][j]["visual"] = v; };
  };
  const char* pus = "hexapod_6pus.json";
  const char* rpr = "planar_3rpr.json";
  expect_refused(pus, body_visual({{"shape", "cone"}}), body + ".shape");
  expect_refused(pus, body_visual({{"shape", "box"}}), body + ".size");
  expect_refused(pus, body_visual({{"shape", "box"}, {"size", {0.1, 0.1}}}), body + ".size");
  expect_refused(pus, body_visual({{"shape", "box"}, {"size", {0.1, 0.1, 0.1}}, {"radius", 0.1}}), body + ".radius");
  expect_refused(pus, body_visual({{"shape", "cylinder"}, {"size", {0.1, 0.1, 0.1}}}), body + ".size");
  expect_refused(pus, body_visual({{"shape", "sphere"}, {"length", 0.2}}), body + ".length");
  expect_refused(pus, body_visual({{"shape", "capsule"}, {"radius", -0.01}}), body + ".radius");
  expect_refused(pus, body_visual({{"shape", "capsule"}, {"radius", 0.0}}), body + ".radius");
  expect_refused(pus, body_visual({{"colour", {1.2, 0.5, 0.5}}}), body + ".colour");
  expect_refused(pus, body_visual({{"colour", {0.5, 0.5}}}), body + ".colour");
  expect_refused(pus, body_visual({{"color", {0.5, 0.5, 0.5}}}), body + ".color");  // unknown field
  expect_refused(pus, body_visual({{"origin", {{"xyz", {0, 0}}}}}), body + ".origin.xyz");
  expect_refused(pus, joint_visual(0, {{"origin", {{"xyz", {0, 0, 0}}}}}), joint + ".origin");  // joints take none
  expect_refused(pus, joint_visual(1, {{"rail", true}}), "chains[0].joints[1].visual.rail");    // a revolute
  expect_refused(pus, joint_visual(0, {{"rail", "yes"}}), joint + ".rail");
  expect_refused(pus, joint_visual(0, {{"rail", {{"length", -1}}}}), joint + ".rail.length");
  expect_refused(pus, joint_visual(0, {{"rail", {{"width", 0.1}}}}), joint + ".rail.width");
  expect_refused(rpr, joint_visual(1, {{"rail", true}}), "chains[0].joints[1].visual.rail");  // not on the base
  expect_refused(rpr, [](nlohmann::json& m) { m["platform"]["visual"] = {{"shape", "sphere"}, {"radius", "big"}}; },
                 "platform.visual.radius");
}

TEST_F(VisualFields, BadVisualIsExitCodeTwoWithOneLine) {
  const std::string mech = edited("hexapod_6pus.json", [](nlohmann::json& m) {
    m["chains"][2]["bodies"][1]["visual"] = {{"shape", "torus"}};
  });
  nlohmann::json scene = nlohmann::json::parse(test::slurp(test::scene_path(kHexapod)));
  scene["mechanism"] = mech;
  const fs::path sp = scratch.path() / "scene.json";
  std::ofstream(sp) << scene.dump(1);
  const test::RunResult r = test::run_loopsim({"inspect", sp.string()}, scratch.path());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(mech), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("chains[2].bodies[1].visual.shape"), std::string::npos) << r.err;
}

// [SECTION] defaults -----------------------------------------------------------------

TEST(VisualDefaults, RailsOverTheStrokeOfPrismaticJointsOnTheBase) {
  const Scene scene = test::scene(kHexapod);
  const MechanismView view(scene.mechanism);
  const std::vector<DrawItem> items = home_items(scene, view);
  int rails = 0, carriages = 0;
  for (const DrawItem& it : items) {
    if (it.shape != Shape::Box) continue;
    const Eigen::Vector3d x = column(it, 0);
    if (it.fixed && it.material == Material::Base && std::abs(x.normalized().z()) > 0.999 && x.norm() > 0.2) {
      // a vertical bar covering the stroke 0.02 .. 0.6 m (plus the carriage)
      const Eigen::Vector3d c = column(it, 3);
      EXPECT_LE(c.z() - x.norm(), 0.02 + 1e-9);
      EXPECT_GE(c.z() + x.norm(), 0.6 - 1e-9);
      ++rails;
    }
    // the carriage body: its visual box, 7 x 7 x 10 cm, in the actuated colour (it is the slider)
    const double volume = column(it, 0).norm() * column(it, 1).norm() * column(it, 2).norm();
    if (!it.fixed && std::abs(volume - 0.035 * 0.035 * 0.05) < 1e-9) {
      EXPECT_EQ(it.material, Material::Actuated);
      ++carriages;
    }
  }
  EXPECT_EQ(rails, 6);
  EXPECT_EQ(carriages, 6);
  // the reference Stewart platform's sliders sit on a universal joint, not on the base: no rails
  const Scene stewart = test::scene(test::stewart);
  const MechanismView sv(stewart.mechanism);
  for (const DrawItem& it : home_items(stewart, sv))
    EXPECT_FALSE(it.shape == Shape::Box && it.fixed && it.material == Material::Base &&
                 std::abs(column(it, 0).normalized().z()) > 0.999 && column(it, 0).norm() > 0.2);
}

// Joint symbols from their neighbours: a ball no larger than a share of the
// platform, pins no wider than the links next to them allow.
TEST(VisualDefaults, JointSymbolsAreSizedFromTheirNeighbours) {
  const Scene hexapod = test::scene(kHexapod);
  const MechanismView hv(hexapod.mechanism);
  int balls = 0;
  for (const DrawItem& it : home_items(hexapod, hv))
    if (it.shape == Shape::Sphere && it.material == Material::Joint) {
      const double r = column(it, 0).norm();
      EXPECT_LE(r, 0.15 * 0.3 + 1e-9);  // platform radius 0.3 m
      EXPECT_GE(r, 0.015);             // the rod's radius: sqrt(2 * 5.625e-5 / 0.5)
      ++balls;
    }
  EXPECT_EQ(balls, 6);
  const Scene rpr = test::scene(kRpr);
  const MechanismView rv(rpr.mechanism);
  int pins = 0;
  for (const DrawItem& it : home_items(rpr, rv)) {
    if (it.shape != Shape::Cylinder || (it.material != Material::Joint && it.material != Material::Actuated)) continue;
    const Eigen::Vector3d centre = column(it, 3) + 0.5 * column(it, 2);
    if (centre.norm() > 0.3) continue;  // a base pivot (0.5 m out), not a platform pin (0.15 m)
    EXPECT_LE(column(it, 0).norm(), 0.15 * 0.15 + 1e-9) << "a pin hides the 0.15 m platform";
    ++pins;
  }
  EXPECT_EQ(pins, 3);
  // the reference mechanisms keep their sizes: the shoulder's pins 2.2 cm, the Stewart hub 3.9 cm
  const Scene shoulder = test::scene(test::shoulder);
  const MechanismView shv(shoulder.mechanism);
  for (const DrawItem& it : home_items(shoulder, shv)) {
    if (it.shape == Shape::Cylinder && (it.material == Material::Joint || it.material == Material::Actuated)) {
      EXPECT_NEAR(column(it, 0).norm(), 0.022, 1e-9);
    }
  }
  const Scene stewart = test::scene(test::stewart);
  const MechanismView sv(stewart.mechanism);
  for (const DrawItem& it : home_items(stewart, sv)) {
    if (it.shape == Shape::Box && it.material == Material::Joint) {
      EXPECT_NEAR(column(it, 0).norm(), 0.039, 1e-6);
    }
  }
}

TEST(VisualDefaults, LinksAreNeverThinnerThanAFewPixels) {
  Scene scene = test::scene(kRpr);
  for (ChainDesc& c : scene.mechanism.chains)
    for (BodyDesc& b : c.bodies) {
      b.visual = Visual{};
      b.inertia(0, 0) = 0.0;  // a line mass along the link: no radius of its own
    }
  const MechanismView view(scene.mechanism);
  EXPECT_GT(view.min_link_radius(), 0.0);
  int links = 0;
  for (const DrawItem& it : home_items(scene, view))
    if (it.shape == Shape::Cylinder && (it.material == Material::Link || it.material == Material::Rod)) {
      EXPECT_NEAR(column(it, 0).norm(), view.min_link_radius(), 1e-9);
      ++links;
    }
  EXPECT_EQ(links, 6);
}

TEST(VisualDefaults, ColoursOfTheFileReachTheItems) {
  const Scene scene = test::scene(kRpr);
  const MechanismView view(scene.mechanism);
  const std::vector<DrawItem> items = home_items(scene, view);
  ASSERT_EQ(items[0].shape, Shape::Platform);
  EXPECT_TRUE(items[0].has_colour());
  EXPECT_NEAR(items[0].colour.x(), 0.85f, 1e-6);
  int tubes = 0;
  for (const DrawItem& it : items) tubes += it.material == Material::Link && it.has_colour();
  EXPECT_EQ(tubes, 3);
}

// [SECTION] camera -------------------------------------------------------------------

TEST(DefaultCamera, FramesTheBoxInTheAreaThePlotsLeaveFree) {
  for (const char* name : {kRpr, kHexapod}) {
    const Scene scene = test::scene(name);
    const MechanismView view(scene.mechanism);
    Eigen::AlignedBox3d box;  // in the camera's axes: side, up, back
    const Eigen::Matrix3d basis = view_basis(make_camera(view, CameraSettings{}));
    extend_bounds(view, home_items(scene, view), box, basis);
    ASSERT_FALSE(box.isEmpty());
    RenderSettings rs;
    rs.plots.push_back({PlotQuantity::Effort, PlotCorner::TopRight, 5.0});
    const int w = 1280, h = 720;
    const FreeArea area = free_area(rs, w, h, true);
    EXPECT_LT(area.x1, w - 440);  // the plots' column is not free
    const Camera cam = frame_bounds(view, CameraSettings{}, box, area, w, h);
    const Eigen::Matrix4d vp = (cam.projection(double(w) / h) * cam.view()).cast<double>();
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c = basis.transpose() * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      const Eigen::Vector4d p = vp * c.homogeneous();
      const double px = (p.x() / p.w() + 1) * 0.5 * w, py = (1 - p.y() / p.w()) * 0.5 * h;  // top-down
      x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
    EXPECT_GE(x0, area.x0 - 1e-6) << name;
    EXPECT_LE(x1, area.x1 + 1e-6) << name;
    EXPECT_GE(y0, area.y0 - 1e-6) << name;
    EXPECT_LE(y1, area.y1 + 1e-6) << name;
    // and fills it: the box spans at least 80% of the free width or height
    EXPECT_GT(std::max((x1 - x0) / (area.x1 - area.x0), (y1 - y0) / (area.y1 - area.y0)), 0.8) << name;
  }
}

TEST(DefaultCamera, CameraFlagTakesAnOptionalTarget) {
  CameraSettings c;
  cli::parse_camera("-40,25,2.5", c);
  EXPECT_FALSE(c.target.has_value());
  cli::parse_camera("-40,25,2.5,0.1,-0.2,0.6", c);
  ASSERT_TRUE(c.target.has_value());
  EXPECT_NEAR(c.target->y(), -0.2, 1e-15);
  EXPECT_NEAR(*c.distance, 2.5, 1e-15);
  for (const char* bad : {"1,2", "1,2,3,4", "1,2,3,4,5", "1,2,3,0,0,1e7", "1,2,3,0,x,0", "1,2,3,4,5,6,7"})
    EXPECT_THROW(cli::parse_camera(bad, c), InputError) << bad;
}

}  // namespace
}  // namespace loopsim::render
