// loopsim simulate on a scene whose mechanism is in the graph format (the
// general path): the four-bar's CSV keeps the loop closed by plane geometry
// written out here, its energy, and the work of a held crank effort; the
// fields and flags the general path does not take are refused by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The example scene with its mechanism path made absolute, edited.
std::string scene_copy(const ScratchDir& d, const std::function<void(json&)>& edit = {}) {
  std::ifstream in(fs::path(LOOPSIM_ASSETS) / "scenes/four-bar-swing.json");
  json j = json::parse(in);
  j["mechanism"] = (fs::path(LOOPSIM_ASSETS) / "mechanisms/four_bar.json").string();
  if (edit) edit(j);
  const std::string p = (d.path() / "scene.json").string();
  std::ofstream(p) << j.dump(2);
  return p;
}

// Columns: t, crank, coupler (relative), rocker, their rates, energy, work, closure.
// The coupler's end and the rocker's end, and their velocities, from plane geometry.
void expect_closed(const std::vector<double>& r) {
  const double a = r[1], b = r[1] + r[2], c = r[3], da = r[4], db = r[4] + r[5], dc = r[6];
  const double ex = 0.1 * std::cos(a) + 0.35 * std::cos(b) - (0.4 + 0.3 * std::cos(c));
  const double ey = 0.1 * std::sin(a) + 0.35 * std::sin(b) - 0.3 * std::sin(c);
  const double vx = -0.1 * std::sin(a) * da - 0.35 * std::sin(b) * db + 0.3 * std::sin(c) * dc;
  const double vy = 0.1 * std::cos(a) * da + 0.35 * std::cos(b) * db - 0.3 * std::cos(c) * dc;
  EXPECT_LT(std::hypot(ex, ey), 1e-12) << "t = " << r[0];
  EXPECT_LT(std::hypot(vx, vy), 1e-11) << "t = " << r[0];
}

TEST(GraphSimulate, TheFourBarSwingsClosedAndKeepsItsEnergy) {
  ScratchDir d("graph_simulate");
  const RunResult r = run_loopsim({"simulate", scene_copy(d), "--out", (d.path() / "fb.csv").string()}, d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("general path (graph: 3 joints, 1 loop, 1 DOF)"), std::string::npos) << r.out;
  std::vector<std::string> header;
  const auto rows = csv_rows(d.path() / "fb.csv", header);
  ASSERT_EQ(header.size(), 10u);
  EXPECT_EQ(header[1], "crank.pin");
  EXPECT_EQ(header[7], "energy");
  ASSERT_EQ(rows.size(), 2001u);
  EXPECT_DOUBLE_EQ(rows[0][4], 4.0) << "the given crank rate";
  for (const auto& row : rows) expect_closed(row);
  EXPECT_LT(std::abs(rows.back()[7] - rows[0][7]), 1e-7) << "J over 2 s, no effort";
  EXPECT_GT(std::abs(rows.back()[1] - rows[0][1]), 0.5) << "the crank moved";
  d.remove();
}

// Without given rates the four-bar starts at rest; a held crank effort does
// work tau (q(T) - q(0)), and the energy gains it.
TEST(GraphSimulate, AHeldCrankEffortDoesTheWorkTheEnergyGains) {
  ScratchDir d("graph_simulate_work");
  const std::string s = scene_copy(d, [](json& j) {
    j.erase("initial");
    j["actuator"] = {{"law", "constant"}, {"efforts", {{"crank.pin", 0.3}}}};
  });
  const RunResult r = run_loopsim({"simulate", s, "--out", (d.path() / "w.csv").string(), "--duration", "1"}, d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> header;
  const auto rows = csv_rows(d.path() / "w.csv", header);
  ASSERT_EQ(rows.size(), 1001u);
  EXPECT_DOUBLE_EQ(rows[0][4], 0.0);
  ASSERT_EQ(header[7], "crank.pin.effort");
  ASSERT_EQ(header[8], "energy");
  const auto& last = rows.back();
  EXPECT_EQ(last[7], 0.3) << "the held effort";
  const double work = 0.3 * (last[1] - rows[0][1]);
  EXPECT_NEAR(last[9], work, 1e-12);
  EXPECT_GT(std::abs(work), 0.05);
  EXPECT_NEAR(last[8] - rows[0][8], work, 1e-7) << "energy change against the work, J";
  for (const auto& row : rows) expect_closed(row);
  d.remove();
}

// The five-bar's closure by plane geometry: the left distal end on the right one.
void expect_five_bar_closed(const std::vector<double>& r) {
  const double a = r[1], b = r[1] + r[2], c = r[3], e = r[3] + r[4];
  const double ex = 0.25 * std::cos(a) + 0.3 * std::cos(b) - (0.2 + 0.25 * std::cos(c) + 0.3 * std::cos(e));
  const double ey = 0.25 * std::sin(a) + 0.3 * std::sin(b) - (0.25 * std::sin(c) + 0.3 * std::sin(e));
  EXPECT_LT(std::hypot(ex, ey), 1e-12) << "t = " << r[0];
}

// The five-bar swings through the pose where its distal links are stretched
// in line (its motors' partition singular there): the partition switches,
// the loop stays closed, and the energy balance is RK4's, shrinking about
// 2^4 when dt halves.
TEST(GraphSimulate, TheFiveBarSwingsThroughItsStretchedPose) {
  ScratchDir d("graph_simulate_five_bar");
  const std::string scene = (fs::path(LOOPSIM_ASSETS) / "scenes/five-bar-swing.json").string();
  double balance[2];
  for (int k = 0; k < 2; ++k) {
    const std::string out = (d.path() / ("fb" + std::to_string(k) + ".csv")).string();
    const RunResult r = run_loopsim({"simulate", scene, "--out", out, "--dt", k ? "0.0005" : "0.001"}, d.path());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("2 DOF"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("partition switches 0 "), std::string::npos) << "it passes the stretched pose: " << r.out;
    std::vector<std::string> header;
    const auto rows = csv_rows(out, header);
    ASSERT_EQ(header.size(), 12u);
    for (const auto& row : rows) expect_five_bar_closed(row);
    balance[k] = std::abs(rows.back()[9] - rows[0][9]);  // no effort: the energy change is the balance error
  }
  EXPECT_LT(balance[0], 1e-3) << "J over 2 s at 1 ms";
  EXPECT_GT(balance[0] / balance[1], 8.0) << balance[0] << " " << balance[1];
  d.remove();
}

// A four-bar at its change point (0.1 + 0.5 = 0.4 + 0.2), assembled folded
// flat along x: the closure's rank is 1 there and 2 nearby, so the run stops
// before its first step (exit 3) naming both ranks.
TEST(GraphSimulate, AHomeWhereTheClosureLosesRankIsRefused) {
  ScratchDir d("graph_simulate_flat");
  std::ifstream in(fs::path(LOOPSIM_ASSETS) / "mechanisms/four_bar.json");
  json m = json::parse(in);
  m["name"] = "flat-four-bar";
  for (int b = 0; b < 3; ++b) m["bodies"][b]["joint"]["home"] = 0.0;
  m["bodies"][2]["joint"]["origin"]["xyz"] = {0.4, 0, 0};
  m["loops"][0]["a"]["xyz"] = {0.5, 0, 0};  // the coupler 0.5 m
  m["loops"][0]["b"]["xyz"] = {0.2, 0, 0};  // the rocker 0.2 m
  std::ofstream(d.path() / "flat.json") << m.dump(2);
  const std::string s = scene_copy(d, [&](json& j) {
    j["mechanism"] = (d.path() / "flat.json").string();
    j.erase("initial");
  });
  const RunResult r = run_loopsim({"simulate", s, "--out", (d.path() / "flat.csv").string()}, d.path());
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("rank drops at the home pose (1 of 5 rows there, 2 nearby)"), std::string::npos) << r.err;
  d.remove();
}

// The redundantly actuated 3-RRR tracking sines with a PD law: its four
// efforts are distributed (the summary says so) and, weighted by their
// ranges, the weak elbow (+-0.5 N m against +-2) carries less of its range
// than with equal weights.
double peak_elbow_effort(const ScratchDir& d, bool equal_weights) {
  std::ifstream in(fs::path(LOOPSIM_ASSETS) / "scenes/rrr-redundant-track.json");
  json j = json::parse(in);
  j["mechanism"] = (fs::path(LOOPSIM_ASSETS) / "mechanisms/planar_3rrr_redundant.json").string();
  if (equal_weights)
    j["actuator"]["weights"] = {{"leg0.base", 1.0}, {"leg1.base", 1.0}, {"leg2.base", 1.0}, {"leg0.elbow", 1.0}};
  const std::string scene = (d.path() / "rrr.json").string(), out = (d.path() / "rrr.csv").string();
  std::ofstream(scene) << j.dump(2);
  const RunResult r = run_loopsim({"simulate", scene, "--out", out}, d.path());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("efforts of 4 actuated joints over 3 DOF distributed by minimum weighted norm"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(0 evaluations beyond a limit)"), std::string::npos) << r.out;
  std::vector<std::string> header;
  const auto rows = csv_rows(out, header);
  const size_t col = std::find(header.begin(), header.end(), "leg0.elbow.effort") - header.begin();
  EXPECT_LT(col, header.size());
  double peak = 0.0;
  for (const auto& row : rows) peak = std::max(peak, std::abs(row[col]));
  return peak;
}

TEST(GraphSimulate, RedundantActuatorsShareTheEffortByTheirRanges) {
  ScratchDir d("graph_simulate_redundant");
  const double weighted = peak_elbow_effort(d, false), equal = peak_elbow_effort(d, true);
  EXPECT_GT(weighted, 0.0);
  EXPECT_LT(weighted, 0.5 * equal) << "N m: the elbow's share with range weights against equal weights";
  d.remove();
}

void expect_refused(const std::vector<std::string>& args, const std::string& what) {
  ScratchDir d("graph_simulate_bad");
  const RunResult r = run_loopsim(args, d.path());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  d.remove();
}

TEST(GraphSimulate, WhatTheGeneralPathDoesNotTakeIsRefusedByName) {
  ScratchDir d("graph_simulate_fields");
  expect_refused({"simulate", scene_copy(d, [](json& j) { j["actuator"]["law"] = "csv"; })}, "field 'actuator.law'");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["actuator"] = {{"law", "pd"}, {"kp", 1.0}, {"kd", 0.1}, {"weights", {{"crank.pin", -1.0}}}};
                  })},
                 "field 'actuator.weights'");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["actuator"] = {{"law", "pd"}, {"kp", 1.0}, {"kd", 0.1}, {"weights", {{"rocker.base", 1.0}}}};
                  })},
                 "joint 'rocker.base' is not actuated");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["actuator"] = {{"law", "pd"}, {"kp", 1.0}, {"kd", 0.1}, {"limits", {{"crank.pin", {1.0, -1.0}}}}};
                  })},
                 "field 'actuator.limits.crank.pin'");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["actuator"] = {{"law", "pd"}, {"kp", 1.0}, {"kd", 0.1}, {"limits", {{"crank.pin", {-1.0}}}}};
                  })},
                 "field 'actuator.limits.crank.pin'");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["actuator"] = {{"law", "constant"}, {"efforts", {{"coupler.pin", 1.0}}}};
                  })},
                 "is not actuated");
  expect_refused({"simulate", scene_copy(d, [](json& j) { j["initial"]["rates"] = {{"elbow", 1.0}}; })},
                 "no joint named 'elbow'");
  expect_refused({"simulate", scene_copy(d, [](json& j) {
                    j["initial"]["rates"] = {{"crank.pin", 1.0}, {"rocker.base", 1.0}};
                  })},
                 "do not fit its 1 degrees of freedom");
  expect_refused({"simulate", scene_copy(d, [](json& j) { j["solver"]["integrator"] = "euler"; })},
                 "field 'solver.integrator'");
  expect_refused({"simulate", scene_copy(d), "--tol", "1e-9"}, "--tol: only rk45");
  expect_refused({"simulate", scene_copy(d), "--integrator", "rk45", "--tol", "0"}, "--tol");
  expect_refused({"simulate", scene_copy(d), "--method", "ictm"}, "--method");
  expect_refused({"simulate", scene_copy(d), "--ode-erp", "0.5"}, "need --compare-ode");
  expect_refused({"render", scene_copy(d), "--out", (d.path() / "frames").string(), "--compare-ode"}, "no ODE ghost");
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
