// Chain-format mechanism files that are not fully parallel load as written
// and run on the general path: the planar shoulder's file with one leg
// removed (two R-R-R legs on the platform: 3 DOF, 2 actuated, one passive
// freedom), and with a fourth actuated joint (redundant actuation). The
// assembly puts each chain at the platform's home pose from its seeds, so
// the shoulder's home is where the file puts it; the scene names joints
// "chain/joint".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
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

// A chain joint's "range" bounds the motion on the general path too (the
// Stewart platform's sliders as a graph); a "branch" only picks the assembly,
// which the home targets do there, so the shoulder's joints stay unbounded.
TEST(ChainGeneral, RangesCarryOverToTheGeneralPathAndBranchesDoNot) {
  const GraphFile stewart = load_graph_file((fs::path(LOOPSIM_ASSETS) / "mechanisms/stewart_platform.json").string());
  int bounded = 0;
  for (const GraphJoint& j : stewart.mechanism.joints)
    if (j.has_range()) {
      ++bounded;
      EXPECT_NE(j.name.find("/slider"), std::string::npos) << j.name;
      EXPECT_DOUBLE_EQ(j.lower, 0.9);
      EXPECT_DOUBLE_EQ(j.upper, 1.5);
    }
  EXPECT_EQ(bounded, 6);
  const GraphFile shoulder_graph = load_graph_file((fs::path(LOOPSIM_ASSETS) / "mechanisms/planar_shoulder.json").string());
  for (const GraphJoint& j : shoulder_graph.mechanism.joints) EXPECT_FALSE(j.has_range()) << j.name;
}

// The four reference scenes, whole, on both paths (`simulate SCENE` and
// `simulate SCENE --path general`) at rk45 tol 1e-13: every row's actuated
// coordinates (rad, and m for the Stewart platform's sliders) agree to
// 1e-12, their rates and the energy to round-off's growth, each path
// changing its independent joints by its own rule. At rk4 1 ms the two
// differ by RK4's truncation error instead (its stages leave the closure,
// and off it the two paths' rate maps differ, as the fast path's ICTM and
// PCDM do: 1e-10..1e-9 after one step of stewart-track).
struct PathRun {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  size_t col(const std::string& name) const {
    const size_t c = std::find(header.begin(), header.end(), name) - header.begin();
    EXPECT_LT(c, header.size()) << name;
    return std::min(c, header.size() - 1);
  }
};

PathRun run_path(const ScratchDir& d, const std::string& scene, const std::string& path) {
  const std::string csv = (d.path() / (scene + "." + path + ".csv")).string();
  const RunResult r = run_loopsim({"simulate", (fs::path(LOOPSIM_ASSETS) / "scenes" / (scene + ".json")).string(),
                                   "--path", path, "--integrator", "rk45", "--tol", "1e-13", "--out", csv}, d.path());
  EXPECT_EQ(r.code, 0) << r.err;
  if (path == "general") {
    EXPECT_NE(r.out.find("general path (graph:"), std::string::npos) << r.out;
  }
  PathRun p;
  p.rows = csv_rows(csv, p.header);
  return p;
}

TEST(ChainGeneral, TheReferenceScenesAgreeOnBothPaths) {
  ScratchDir d("chain_general_paths");
  const std::pair<const char*, std::vector<std::string>> scenes[] = {
      {"shoulder-track", {"leg0/base", "leg1/base", "leg2/base"}},
      {"shoulder-coast", {"leg0/base", "leg1/base", "leg2/base"}},
      {"stewart-track", {"leg0/slider", "leg1/slider", "leg2/slider", "leg3/slider", "leg4/slider", "leg5/slider"}},
      {"stewart-sway", {"leg0/slider", "leg1/slider", "leg2/slider", "leg3/slider", "leg4/slider", "leg5/slider"}},
  };
  for (const auto& [scene, actuated] : scenes) {
    const PathRun fast = run_path(d, scene, "fast"), general = run_path(d, scene, "general");
    ASSERT_EQ(fast.rows.size(), general.rows.size()) << scene;
    ASSERT_GE(fast.rows.size(), 3001u) << scene;
    double dq = 0.0, dqd = 0.0, de = 0.0, travel = 0.0;
    for (size_t i = 0; i < actuated.size(); ++i) {
      const size_t qf = fast.col("q_a" + std::to_string(i)), vf = fast.col("qd_a" + std::to_string(i));
      const size_t qg = general.col(actuated[i]), vg = general.col(actuated[i] + ".rate");
      for (size_t k = 0; k < fast.rows.size(); ++k) {
        dq = std::max(dq, std::abs(fast.rows[k][qf] - general.rows[k][qg]));
        dqd = std::max(dqd, std::abs(fast.rows[k][vf] - general.rows[k][vg]));
        travel = std::max(travel, std::abs(fast.rows[k][qf] - fast.rows[0][qf]));
      }
    }
    const size_t ef = fast.col("energy"), eg = general.col("energy");
    for (size_t k = 0; k < fast.rows.size(); ++k) de = std::max(de, std::abs(fast.rows[k][ef] - general.rows[k][eg]));
    std::printf("%s: fast against general path at rk45 1e-13, actuated coordinates %.3g, rates %.3g, energy %.3g J\n", scene,
                dq, dqd, de);
    EXPECT_LT(dq, 1e-12) << scene << ": rad or m";
    EXPECT_LT(dqd, 1e-10) << scene << ": rad/s or m/s";
    EXPECT_LT(de, 1e-10) << scene << ": J";
    EXPECT_GT(travel, 0.01) << scene << ": it moves";
  }
  d.remove();
}

// What the general path does not take of a chain scene is refused with one
// line naming the field or the flag; a flag overrides the scene's setting.
TEST(ChainGeneral, TheGeneralPathRefusesWhatItDoesNotTakeByName) {
  ScratchDir d("chain_general_refusals");
  auto scene = [&](const std::function<void(json&)>& edit) {
    std::ifstream in(fs::path(LOOPSIM_ASSETS) / "scenes/shoulder-track.json");
    json j = json::parse(in);
    j["mechanism"] = (fs::path(LOOPSIM_ASSETS) / "mechanisms/planar_shoulder.json").string();
    j["duration"] = 0.01;
    edit(j);
    return write(d, "scene.json", j);
  };
  auto run = [&](const std::string& file, std::vector<std::string> extra) {
    std::vector<std::string> args{"simulate", file, "--path", "general", "--out", (d.path() / "o.csv").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_loopsim(args, d.path());
  };
  const std::pair<std::function<void(json&)>, std::string> refused[] = {
      {[](json& j) { j["actuator"]["period"] = 0.002; }, "field 'actuator.period'"},
      {[](json& j) { j["solver"]["integrator"] = "heun"; }, "field 'solver.integrator'"},
  };
  for (const auto& [edit, field] : refused) {
    const RunResult r = run(scene(edit), {});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  const std::string heun = scene([](json& j) { j["solver"]["integrator"] = "heun"; });
  const RunResult over = run(heun, {"--integrator", "rk4"});
  EXPECT_EQ(over.code, 0) << over.err;
  EXPECT_NE(over.out.find("general path"), std::string::npos) << over.out;
  const RunResult method = run(heun, {"--method", "hocm"});
  EXPECT_EQ(method.code, 2);
  EXPECT_NE(method.err.find("--method"), std::string::npos) << method.err;
  const RunResult fast = run_loopsim({"simulate", (fs::path(LOOPSIM_ASSETS) / "scenes/four-bar-swing.json").string(),
                                      "--path", "fast", "--out", (d.path() / "o.csv").string()}, d.path());
  EXPECT_EQ(fast.code, 2);
  EXPECT_NE(fast.err.find("--path fast"), std::string::npos) << fast.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
