// loopsim inspect on a joint graph: the cuts loopsim chose, a line per loop
// with why and the joints round it, the same analysis as the hand-cut file,
// and bad input as exit 2 with one line naming the field.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "fixtures.hpp"
#include "run_loopsim.hpp"

namespace loopsim::test {
namespace {

using nlohmann::json;

std::string mechanism(const std::string& name) { return std::string(LOOPSIM_ASSETS) + "/mechanisms/" + name + ".json"; }

json four_bar_joints() {
  std::ifstream in(mechanism("four_bar_joints"));
  return json::parse(in);
}

std::string write(const ScratchDir& d, const std::string& name, const json& j) {
  const std::string p = (d.path() / name).string();
  std::ofstream(p) << j.dump(2);
  return p;
}

// From the "rank" line on, what inspect says about a mechanism.
std::string analysis(const std::string& out) { return out.substr(out.find("\nrank ")); }

TEST(InspectJointGraph, SaysWhichJointItCutAndWhy) {
  ScratchDir d("inspect_joint_graph");
  const RunResult r = run_loopsim({"inspect", mechanism("four_bar_joints")}, d.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cuts       chosen by loopsim: 1 of 4 joints"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  rocker.pin     revolute, cut: both its bodies were in the tree before it came up; closes "
                       "the loop through coupler.pin crank.pin rocker.base\n"),
            std::string::npos)
      << r.out;
  const RunResult hand = run_loopsim({"inspect", mechanism("four_bar")}, d.path());
  ASSERT_EQ(hand.code, 0) << hand.err;
  EXPECT_EQ(hand.out.find("cuts "), std::string::npos) << "a hand-cut file has no chosen cuts";
  EXPECT_EQ(analysis(r.out), analysis(hand.out)) << "the same rank, partition and assembled home";
  d.remove();
}

// A ball between the coupler's middle and a slider on two rails (x, then y)
// from the ground: always a cut, and its line says so; the rails are tree
// joints, and the freedoms stay one.
TEST(InspectJointGraph, AJointOfMoreThanOneDofIsAlwaysACut) {
  ScratchDir d("inspect_joint_graph_ball");
  json j = four_bar_joints();
  j["bodies"].push_back({{"name", "carriage"}, {"mass", 0.2}});
  j["bodies"].push_back({{"name", "slider"}, {"mass", 0.1}});
  const json ball = {{"name", "ball"}, {"type", "spherical"}, {"parent", "coupler"}, {"child", "slider"},
                     {"origin", {{"xyz", {0.175, 0, 0}}}}};
  j["joints"].insert(j["joints"].begin(), ball);
  j["joints"].push_back({{"name", "x.rail"}, {"type", "prismatic"}, {"parent", "ground"}, {"child", "carriage"},
                         {"axis", {1, 0, 0}}, {"home", 0.1}});
  j["joints"].push_back({{"name", "y.rail"}, {"type", "prismatic"}, {"parent", "carriage"}, {"child", "slider"},
                         {"axis", {0, 1, 0}}, {"home", 0.2}});
  const RunResult r = run_loopsim({"inspect", write(d, "ball.json", j)}, d.path());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("cuts       chosen by loopsim: 2 of 7 joints"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  ball           spherical, cut: only a 1-DOF joint can be a tree joint; closes the loop "
                       "through coupler.pin crank.pin x.rail y.rail\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  rocker.pin     revolute, cut"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("= 1 degrees of freedom"), std::string::npos) << r.out;
  d.remove();
}

TEST(InspectJointGraph, BadInputIsExitTwoWithOneLineNamingTheField) {
  ScratchDir d("inspect_joint_graph_bad");
  json j = four_bar_joints();
  j["bodies"].push_back({{"name", "loose"}, {"mass", 1.0}});
  RunResult r = run_loopsim({"inspect", write(d, "loose.json", j)}, d.path());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("field 'joints'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'loose'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  j = four_bar_joints();
  j["joints"][1]["child"] = "crank";
  r = run_loopsim({"inspect", write(d, "self.json", j)}, d.path());
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("field 'joints[1].child'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  d.remove();
}

}  // namespace
}  // namespace loopsim::test
