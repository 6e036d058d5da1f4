// loopsim inspect on a mechanism file in the graph format: the degrees of
// freedom from the closure's rank, the redundant rows by name, the partition
// and the assembled home; a mechanism that cannot move (exit 2, naming
// 'loops') and one that does not assemble (exit 3, the closest residual).
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;

json four_bar() {
  std::ifstream in(data_path("graph-four-bar"));
  return json::parse(in);
}

std::string write(const ScratchDir& d, const std::string& name, const json& j) {
  const std::string p = (d.path() / name).string();
  std::ofstream(p) << j.dump(2);
  return p;
}

TEST(InspectGraph, TheFourBarHasOneDofAndThreeRedundantRows) {
  ScratchDir d("inspect_graph");
  const RunResult r = run_loopsim({"inspect", data_path("graph-four-bar")}, d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("rank       2 of 5 rows"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("= 1 degrees of freedom"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rocker.pin.z rocker.pin.x_a.z_b rocker.pin.y_a.z_b"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("independent crank.pin\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dependent   coupler.pin rocker.base\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("assembled  closure residual"), std::string::npos) << r.out;
  d.remove();
}

// A second cut pins the coupler's middle to a stub on the ground: 3 + 1 joints,
// 2 + 2 independent rows: nothing can move.
TEST(InspectGraph, AMechanismThatCannotMoveIsBadInputNamingTheLoops) {
  ScratchDir d("inspect_graph_locked");
  json j = four_bar();
  j["loops"].push_back({{"name", "lock"},
                        {"closes", "revolute"},
                        {"a", {{"body", "coupler"}, {"xyz", {0.175, 0, 0}}}},
                        {"b", {{"body", "ground"}, {"xyz", {0.2, 0.25, 0}}}}});
  const RunResult r = run_loopsim({"inspect", write(d, "locked.json", j)}, d.path());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("field 'loops'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot move"), std::string::npos) << r.err;
  d.remove();
}

// The rocker's base 1.5 m away: crank, coupler and rocker (0.75 m in all)
// cannot span it, so the loop does not close (exit 3).
TEST(InspectGraph, NoAssemblyIsExitThreeWithTheClosestResidual) {
  ScratchDir d("inspect_graph_open");
  json j = four_bar();
  j["bodies"][2]["joint"]["origin"]["xyz"] = {1.5, 0, 0};
  const RunResult r = run_loopsim({"inspect", write(d, "open.json", j)}, d.path());
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("no assembly"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("closest residual"), std::string::npos) << r.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
