// Chain-format mechanism files that are not fully parallel load as written
// and run on the general path: the planar shoulder's file with one leg
// removed (two R-R-R legs on the platform: 3 DOF, 2 actuated, one passive
// freedom), and with a fourth actuated joint (redundant actuation). The
// assembly puts each chain at the platform's home pose from its seeds, so
// the shoulder's home is where the file puts it; the scene names joints
// "chain/joint".
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/step/graph_simulator.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json shoulder() {
  std::ifstream in(fs::path(LOOPSIM_ASSETS) / "mechanisms/planar_shoulder.json");
  return json::parse(in);
}

std::string write(const ScratchDir& d, const std::string& name, const json& j) {
  const std::string p = (d.path() / name).string();
  std::ofstream(p) << j.dump(2);
  return p;
}

json two_legs() {
  json m = shoulder();
  m["name"] = "two-leg-shoulder";
  m["chains"].erase(2);
  return m;
}

TEST(ChainGeneral, TwoLegsOfTheShoulderLoadAsWrittenWithAPassiveFreedom) {
  ScratchDir d("chain_general_inspect");
  const RunResult r = run_loopsim({"inspect", write(d, "two.json", two_legs())}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("chain format, not fully parallel"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("6 joints - 3 = 3 degrees of freedom"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 actuated joints, 3 DOF: 1 passive freedom"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("independent leg0/base leg1/base"), std::string::npos) << r.out;
  d.remove();
}

// The full shoulder with leg0's elbow driven too: its home assembles where
// the fast path's does (the platform at the origin), and it is redundantly
// actuated.
TEST(ChainGeneral, AFourthActuatorMakesTheShoulderRedundantAndItsHomeIsTheFilesPose) {
  ScratchDir d("chain_general_redundant");
  json m = shoulder();
  m["chains"][0]["joints"][1]["actuated"] = true;
  const std::string file = write(d, "redundant.json", m);
  const RunResult r = run_loopsim({"inspect", file}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 actuated joints over 3 DOF: redundant by 1"), std::string::npos) << r.out;
  const GraphFile f = load_graph_file(file);
  ASSERT_EQ(f.home_targets.size(), 3u);
  GraphSimulator sim(f.mechanism, Eigen::Vector3d::Zero(), 1e-3, f.home, {}, f.home_targets);
  // every chain's end frame at the platform's home pose: the targets' residual
  GraphMechanism at_home = f.mechanism;
  at_home.cuts = f.home_targets;
  GraphData d_home = make_graph_data(at_home);
  graph_positions(at_home, d_home, sim.q());
  graph_constraints(at_home, d_home, false);
  EXPECT_LT(d_home.phi.cwiseAbs().maxCoeff(), 1e-12) << "the platform at the file's home pose";
  d.remove();
}

// The two-leg shoulder coasting without gravity from a leg0/base rate: its
// loop stays closed, its energy kept to rk4's level; a chain scene's
// array-valued fields are refused naming the field.
TEST(ChainGeneral, TheTwoLegShoulderCoastsClosed) {
  ScratchDir d("chain_general_simulate");
  json s = {{"name", "two-legs"},
            {"mechanism", write(d, "two.json", two_legs())},
            {"duration", 1.0},
            {"initial", {{"rates", {{"leg0/base", 1.5}, {"leg1/base", -0.5}}}}},
            {"solver", {{"dt", 0.001}}}};
  const std::string out = (d.path() / "two.csv").string();
  const RunResult r = run_loopsim({"simulate", write(d, "scene.json", s), "--out", out}, d.path());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("(graph: 6 joints, 1 loop, 3 DOF)"), std::string::npos) << r.out;
  std::vector<std::string> header;
  const auto rows = csv_rows(out, header);
  ASSERT_EQ(rows.size(), 1001u);
  ASSERT_EQ(header[1], "leg0/base");
  const size_t energy = header.size() - 3, closure = header.size() - 1;
  ASSERT_EQ(header[energy], "energy");
  double moved = 0.0;
  for (const auto& row : rows) {
    EXPECT_LT(row[closure], 1e-12) << "t = " << row[0];
    moved = std::max(moved, std::abs(row[1] - rows[0][1]));
  }
  EXPECT_GT(moved, 0.3) << "rad";
  EXPECT_LT(std::abs(rows.back()[energy] - rows[0][energy]), 1e-8 * rows[0][energy]) << "J: no gravity, no effort";
  s["actuator"] = {{"law", "constant"}, {"efforts", {1.0, 2.0}}};
  const RunResult bad = run_loopsim({"simulate", write(d, "bad.json", s), "--out", out}, d.path());
  EXPECT_EQ(bad.code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("field 'actuator.efforts'"), std::string::npos) << bad.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
