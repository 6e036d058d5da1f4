// The checks of a run on the general path, through `loopsim simulate`: a
// joint's "range" in a graph file, checked at the assembled home (exit 2
// naming the field) and after every step under the scene's "limits" policy
// (stop: exit 3 naming the joint, its value and the time, with the rows up to
// then kept; warn: one warning line and exit 0; ignore: nothing); a range
// that is not [lower, upper]; and a run that diverges (exit 3 naming the step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json asset(const std::string& rel) {
  std::ifstream in(fs::path(LOOPSIM_ASSETS) / rel);
  return json::parse(in);
}

// four-bar-swing with its mechanism written to d, the rocker pin given `range`.
std::string four_bar_scene(const ScratchDir& d, const json& range, const std::string& limits) {
  json m = asset("mechanisms/four_bar.json");
  for (json& b : m["bodies"])
    if (b["joint"]["name"] == "rocker.base") b["joint"]["range"] = range;
  std::ofstream(d.path() / "four_bar.json") << m.dump(2);
  json s = asset("scenes/four-bar-swing.json");
  s["mechanism"] = (d.path() / "four_bar.json").string();
  if (!limits.empty()) s["limits"] = limits;
  const std::string p = (d.path() / "scene.json").string();
  std::ofstream(p) << s.dump(2);
  return p;
}

struct RockerRun {
  RunResult r;
  std::vector<std::vector<double>> rows;
  size_t col = 0;
};

RockerRun run(const ScratchDir& d, const json& range, const std::string& limits) {
  RockerRun out;
  const std::string csv = (d.path() / "run.csv").string();
  fs::remove(csv);
  out.r = run_loopsim({"simulate", four_bar_scene(d, range, limits), "--out", csv}, d.path());
  if (!fs::exists(csv)) return out;
  std::vector<std::string> header;
  out.rows = csv_rows(csv, header);
  out.col = std::find(header.begin(), header.end(), "rocker.base") - header.begin();
  EXPECT_LT(out.col, header.size());
  return out;
}

// The rocker's swing without a range, and a range about its start that it leaves.
struct Swing {
  double start, low, high;
};
Swing rocker_swing(const ScratchDir& d) {
  const RockerRun free = run(d, json::array({-10.0, 10.0}), "");
  EXPECT_EQ(free.r.code, 0) << free.r.err;
  Swing s{free.rows.at(0).at(free.col), 1e9, -1e9};
  for (const auto& row : free.rows) {
    s.low = std::min(s.low, row[free.col]);
    s.high = std::max(s.high, row[free.col]);
  }
  EXPECT_GT(s.high - s.low, 0.2) << "rad: the rocker swings";
  return s;
}

TEST(GraphChecks, AJointLeavingItsRangeStopsTheRunNamingItAndKeepsTheRows) {
  ScratchDir d("graph_checks_stop");
  const Swing s = rocker_swing(d);
  const RockerRun r = run(d, json::array({s.start - 0.05, s.start + 0.05}), "");  // "stop" by default
  EXPECT_EQ(r.r.code, 3) << r.r.out << r.r.err;
  EXPECT_NE(r.r.err.find("joint 'rocker.base' left its range at t = "), std::string::npos) << r.r.err;
  EXPECT_EQ(std::count(r.r.err.begin(), r.r.err.end(), '\n'), 1) << r.r.err;
  ASSERT_GT(r.rows.size(), 1u) << "the rows up to the stop are kept";
  EXPECT_LT(r.rows.size(), 2001u);
  for (const auto& row : r.rows) {
    EXPECT_GE(row[r.col], s.start - 0.05);
    EXPECT_LE(row[r.col], s.start + 0.05);
  }
  d.remove();
}

TEST(GraphChecks, UnderWarnTheRunGoesOnAndSaysSoOnce) {
  ScratchDir d("graph_checks_warn");
  const Swing s = rocker_swing(d);
  const RockerRun warn = run(d, json::array({s.start - 0.05, s.start + 0.05}), "warn");
  EXPECT_EQ(warn.r.code, 0) << warn.r.err;
  EXPECT_EQ(warn.rows.size(), 2001u);
  EXPECT_NE(warn.r.err.find("warning: "), std::string::npos) << warn.r.err;
  EXPECT_NE(warn.r.err.find("ended with a joint outside its range; the first: joint 'rocker.base'"),
            std::string::npos) << warn.r.err;
  const RockerRun ignore = run(d, json::array({s.start - 0.05, s.start + 0.05}), "ignore");
  EXPECT_EQ(ignore.r.code, 0) << ignore.r.err;
  EXPECT_EQ(ignore.r.err.find("warning"), std::string::npos) << ignore.r.err;
  const RockerRun inside = run(d, json::array({s.low - 0.01, s.high + 0.01}), "");
  EXPECT_EQ(inside.r.code, 0) << "a range the swing stays in: " << inside.r.err;
  d.remove();
}

TEST(GraphChecks, AHomeOutsideTheRangeAndABadRangeAreRefusedNamingTheField) {
  ScratchDir d("graph_checks_home");
  const Swing s = rocker_swing(d);
  const RockerRun home = run(d, json::array({s.start + 0.1, s.start + 0.2}), "");
  EXPECT_EQ(home.r.code, 2) << home.r.err;
  EXPECT_NE(home.r.err.find("field 'range': joint 'rocker.base' is at"), std::string::npos) << home.r.err;
  EXPECT_NE(home.r.err.find("at the assembled home, outside its range"), std::string::npos) << home.r.err;
  for (const json& bad : {json::array({1.0, 0.5}), json::array({0.0}), json::array({0.0, 1e4}), json("wide")}) {
    const RockerRun r = run(d, bad, "");
    EXPECT_EQ(r.r.code, 2) << bad << ": " << r.r.err;
    EXPECT_NE(r.r.err.find("range"), std::string::npos) << bad << ": " << r.r.err;
    EXPECT_EQ(std::count(r.r.err.begin(), r.r.err.end(), '\n'), 1) << r.r.err;
  }
  const RockerRun policy = run(d, json::array({-10.0, 10.0}), "sometimes");
  EXPECT_EQ(policy.r.code, 2);
  EXPECT_NE(policy.r.err.find("limits"), std::string::npos) << policy.r.err;
  d.remove();
}

// In a joint graph (loopsim picks the cuts) a tree joint's range is checked
// as in the tree format; a range on the joint that is cut is refused.
TEST(GraphChecks, AJointGraphsRangesAreCheckedAndACutsIsRefused) {
  ScratchDir d("graph_checks_joints");
  const Swing s = rocker_swing(d);
  json m = asset("mechanisms/four_bar_joints.json");
  for (json& j : m["joints"])
    if (j["name"] == "rocker.base") j["range"] = {s.start - 0.05, s.start + 0.05};
  std::ofstream(d.path() / "joints.json") << m.dump(2);
  json sc = asset("scenes/four-bar-swing.json");
  sc["mechanism"] = (d.path() / "joints.json").string();
  std::ofstream(d.path() / "joints-scene.json") << sc.dump(2);
  const auto simulate = [&] {
    return run_loopsim({"simulate", (d.path() / "joints-scene.json").string(), "--out", (d.path() / "j.csv").string()},
                       d.path());
  };
  const RunResult stop = simulate();
  EXPECT_EQ(stop.code, 3) << stop.err;
  EXPECT_NE(stop.err.find("joint 'rocker.base' left its range"), std::string::npos) << stop.err;
  for (json& j : m["joints"]) {
    j.erase("range");
    if (j["name"] == "rocker.pin") j["range"] = {-1.0, 1.0};
  }
  std::ofstream(d.path() / "joints.json") << m.dump(2);
  const RunResult cut = simulate();
  EXPECT_EQ(cut.code, 2) << cut.err;
  EXPECT_NE(cut.err.find("range"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("it is cut"), std::string::npos) << cut.err;
  d.remove();
}

// A light pendulum (no loop) under a held effort of 1e6 N m: its rate passes
// 1e6 rad/s in the first step, and the run stops there, naming the step.
TEST(GraphChecks, ARunThatDivergesStopsNamingTheStep) {
  ScratchDir d("graph_checks_diverge");
  const json m = {{"name", "light-pendulum"},
                  {"bodies", json::array({{{"name", "bob"},
                                           {"mass", 1e-3},
                                           {"com", {0.01, 0.0, 0.0}},
                                           {"joint", {{"name", "pin"}, {"type", "revolute"}, {"parent", "ground"},
                                                      {"axis", {0, 0, 1}}, {"actuated", true}}}}})}};
  std::ofstream(d.path() / "pendulum.json") << m.dump(2);
  const json s = {{"name", "push"},
                  {"mechanism", (d.path() / "pendulum.json").string()},
                  {"actuator", {{"law", "constant"}, {"efforts", {{"pin", 1e6}}}}}};
  std::ofstream(d.path() / "push.json") << s.dump(2);
  const RunResult r = run_loopsim({"simulate", (d.path() / "push.json").string(), "--out",
                                   (d.path() / "push.csv").string()}, d.path());
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("diverged in the step from t = 0.000000 s: an independent rate passed 1e6"), std::string::npos)
      << r.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
