// The shipped graph examples through the binary: `loopsim inspect` on each
// mechanism prints its degrees of freedom, its actuation (the 3-RRR's
// redundant) and the redundant rows of its planar loops, and `loopsim simulate` runs each scene (exit 0) with every
// row of its CSV closed, the energy balanced against the held efforts' work,
// and the mechanism moving.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct ExampleScene {
  const char* scene;      // assets/scenes/<scene>.json
  const char* mechanism;  // assets/mechanisms/<mechanism>.json
  int joints, loops, actuated, dof, redundant;
};

const ExampleScene kExamples[] = {
    {"delta-sway", "delta", 18, 5, 3, 3, 0},
    {"ruu-sway", "translational_3ruu", 11, 2, 3, 3, 0},
    {"hexapod-rss-sway", "hexapod_6rss", 27, 5, 6, 12, 0},
    {"t3-arm-turn", "t3_arm", 8, 1, 6, 6, 3},
    {"knee-leg-swing", "knee_leg", 4, 1, 2, 2, 3},
    {"rrr-redundant-push", "planar_3rrr_redundant", 7, 2, 4, 3, 6},
};

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string scene_path(const ExampleScene& e) {
  return (fs::path(LOOPSIM_ASSETS) / "scenes" / (std::string(e.scene) + ".json")).string();
}

// The number after `key` (after `from`) in the summary line.
double number_after(const std::string& out, const std::string& key, const std::string& from = "") {
  const size_t at = out.find(key, from.empty() ? 0 : out.find(from));
  EXPECT_NE(at, std::string::npos) << key << " in " << out;
  return at == std::string::npos ? NAN : std::strtod(out.c_str() + at + key.size(), nullptr);
}

class GraphExampleScene : public ::testing::TestWithParam<ExampleScene> {};

TEST_P(GraphExampleScene, InspectPrintsItsDegreesOfFreedom) {
  const ExampleScene& e = GetParam();
  ScratchDir d(std::string("graph_example_inspect_") + e.mechanism);
  const std::string mechanism = (fs::path(LOOPSIM_ASSETS) / "mechanisms" / (std::string(e.mechanism) + ".json")).string();
  const RunResult r = run_loopsim({"inspect", mechanism}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("assembled  closure residual"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("= " + std::to_string(e.dof) + " degrees of freedom"), std::string::npos) << r.out;
  const std::string actuation = "actuation  " + std::to_string(e.actuated) + " actuated joints" +
                               (e.actuated > e.dof ? " over " : ", ") + std::to_string(e.dof) + " DOF";
  EXPECT_NE(r.out.find(actuation), std::string::npos) << r.out;
  if (e.redundant)
    EXPECT_NE(r.out.find("redundant  " + std::to_string(e.redundant) + " rows"), std::string::npos) << r.out;
  else
    EXPECT_EQ(r.out.find("redundant"), std::string::npos) << r.out;
  d.remove();
}

TEST_P(GraphExampleScene, SimulateRunsItsSceneClosedAndBalanced) {
  const ExampleScene& e = GetParam();
  ScratchDir d(std::string("graph_example_simulate_") + e.scene);
  const fs::path out = d.path() / "run.csv";
  const RunResult r = run_loopsim({"simulate", scene_path(e), "--out", out.string()}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  char shape[96];
  std::snprintf(shape, sizeof shape, "(graph: %d joints, %d loop%s, %d DOF)", e.joints, e.loops, e.loops == 1 ? "" : "s",
                e.dof);
  EXPECT_NE(r.out.find(shape), std::string::npos) << r.out;
  EXPECT_LT(number_after(r.out, "largest closure "), 1e-12) << r.out;
  // RK4 at 1 ms over these short runs balances to below 1e-8 of the largest kinetic energy.
  EXPECT_LT(number_after(r.out, "J, ", "balance error "), 1e-7) << r.out;
  const json scene = read_json(fs::path(LOOPSIM_ASSETS) / "scenes" / (std::string(e.scene) + ".json"));
  std::ifstream in(out);
  std::string header, line, first, last;
  std::getline(in, header);
  long rows = 0;
  while (std::getline(in, line)) {
    if (rows++ == 0) first = line;
    last = line;
  }
  EXPECT_EQ(rows, std::lround(scene["duration"].get<double>() / 1e-3) + 1);
  // The joints moved: the largest change of a coordinate from the first row to the last.
  std::stringstream a(first), b(last);
  std::string x, y;
  double moved = 0.0;
  for (int k = 0; k <= e.joints && std::getline(a, x, ',') && std::getline(b, y, ','); ++k)
    if (k > 0) moved = std::max(moved, std::abs(std::stod(y) - std::stod(x)));
  EXPECT_GT(moved, 0.02) << "rad or m";
  std::printf("%s: %s", e.scene, r.out.c_str());
  d.remove();
}

INSTANTIATE_TEST_SUITE_P(Shipped, GraphExampleScene, ::testing::ValuesIn(kExamples),
                         [](const ::testing::TestParamInfo<ExampleScene>& info) {
                           std::string n = info.param.mechanism;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
}  // namespace loopsim::test
