// The graph format of a mechanism file (sim/io/graph_io.hpp): what it reads,
// and a one-line error naming the field for every inconsistency.
#include <gtest/gtest.h>

#include <fstream>

#include "fixtures.hpp"
#include "sim/algorithm/graph_partition.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/model/error.hpp"

namespace loopsim {
namespace {

using nlohmann::json;

json four_bar() {
  std::ifstream in(test::data_path("graph-four-bar"));
  return json::parse(in);
}

TEST(GraphFile, TheFourBarReadsAsWritten) {
  const GraphMechanism g = load_graph_mechanism(test::data_path("graph-four-bar"));
  ASSERT_EQ(g.bodies.size(), 4u);
  EXPECT_EQ(g.bodies[0].name, "ground");
  ASSERT_EQ(g.joints.size(), 3u);
  EXPECT_EQ(g.joints[1].name, "coupler.pin");
  EXPECT_EQ(g.joints[1].parent, 1) << "the coupler hangs from the crank";
  EXPECT_EQ(g.joints[1].child, 2);
  EXPECT_EQ(g.joints[2].parent, 0) << "the rocker from the ground";
  EXPECT_TRUE(g.joints[0].actuated);
  EXPECT_FALSE(g.joints[1].actuated);
  EXPECT_EQ(g.joints[2].origin.p, Eigen::Vector3d(0.4, 0, 0));
  EXPECT_DOUBLE_EQ(g.bodies[2].mass, 1.0);
  EXPECT_DOUBLE_EQ(g.bodies[2].inertia(2, 2), 0.0103);
  ASSERT_EQ(g.cuts.size(), 1u);
  EXPECT_EQ(g.cuts[0].kind, CutKind::Revolute);
  EXPECT_EQ(g.cuts[0].body_a, 2);
  EXPECT_EQ(g.cuts[0].body_b, 3);
  EXPECT_EQ(g.cuts[0].frame_b.p, Eigen::Vector3d(0.3, 0, 0));
  EXPECT_TRUE(is_graph_mechanism(four_bar()));
}

TEST(GraphFile, EveryClosureNameRoundTrips) {
  for (const char* name : {"weld", "point", "revolute", "universal", "prismatic", "planar"}) {
    CutKind k;
    ASSERT_TRUE(parse_cut_kind(name, k)) << name;
    EXPECT_STREQ(cut_kind_name(k), name);
  }
  CutKind k;
  EXPECT_TRUE(parse_cut_kind("spherical", k));
  EXPECT_EQ(k, CutKind::Point);
  EXPECT_FALSE(parse_cut_kind("hinge", k));
}

// Each edit of the four-bar must be refused with a message that names `field`.
void expect_refused(const std::function<void(json&)>& edit, const std::string& field, const std::string& why) {
  json j = four_bar();
  edit(j);
  try {
    read_graph_mechanism(j, "four-bar.json");
    ADD_FAILURE() << "accepted; expected an error naming " << field;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("four-bar.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(GraphFile, BadFieldsAreRefusedNamingTheField) {
  expect_refused([](json& j) { j["loops"][0]["a"]["body"] = "crankshaft"; }, "loops[0].a.body", "no body named");
  expect_refused([](json& j) { j["bodies"][1]["joint"]["parent"] = "nowhere"; }, "bodies[1].joint.parent",
                 "no body named");
  expect_refused([](json& j) { j["loops"][0]["closes"] = "hinge"; }, "loops[0].closes", "unknown closure");
  expect_refused([](json& j) { j["loops"][0]["b"]["body"] = "coupler"; }, "loops[0].b", "onto itself");
  expect_refused([](json& j) { j["bodies"][2]["name"] = "crank"; }, "bodies[2].name", "a second body");
  expect_refused([](json& j) { j["bodies"][2]["joint"]["name"] = "crank.pin"; }, "bodies[2].joint.name",
                 "a second joint");
  expect_refused([](json& j) { j["bodies"][0]["mass"] = -1; }, "bodies[0].mass", "must lie in");
  expect_refused([](json& j) { j["bodies"][0]["joint"]["axis"] = {0, 0, 2}; }, "bodies[0].joint.axis", "unit vector");
  expect_refused([](json& j) { j["bodies"][0]["joint"]["type"] = "ball"; }, "bodies[0].joint.type",
                 "unknown joint type");
  expect_refused([](json& j) { j["bodies"][1]["colour"] = "red"; }, "bodies[1]", "colour");
  expect_refused([](json& j) { j["bodies"] = json::array(); }, "bodies", "no body");
  // a cycle: the crank hangs from the coupler, which hangs from the crank
  expect_refused([](json& j) { j["bodies"][0]["joint"]["parent"] = "coupler"; }, "crank", "cycle");
}

// The file's four-bar through the general path: a revolute cut in a plane
// holds 5 rows of which 2 are independent (the out-of-plane ones hold for
// every planar motion), so 3 joints less 2 rows leave 1 DOF; closing the
// loop from a rough guess with the crank held puts the coupler's end on the
// rocker's (plane geometry written out here, not the path's kinematics).
TEST(GraphFile, TheFourBarFileHasOneDofAndAssembles) {
  const GraphMechanism g = load_graph_mechanism(test::data_path("graph-four-bar"));
  GraphData d = make_graph_data(g);
  Eigen::VectorXd q(3);
  q << 1.0, -0.6, 1.6;  // crank 57 deg; coupler and rocker roughly
  graph_positions(g, d, q);
  graph_constraints(g, d, false);
  graph_constraint_rank(d);
  EXPECT_EQ(d.m, 5);
  EXPECT_EQ(d.rank, 2);
  EXPECT_EQ(d.dof, 1);
  EXPECT_EQ(d.redundant_rows.size(), 3u);
  graph_partition(g, d);
  ASSERT_EQ(d.indep.size(), 1u);
  EXPECT_EQ(d.indep[0], 0) << "the actuated crank is the independent coordinate";
  const GraphClosureResult r = graph_close_loops(g, d, q);
  ASSERT_TRUE(r.converged) << r.residual;
  EXPECT_DOUBLE_EQ(q[0], 1.0) << "the crank is held";
  const Eigen::Vector2d crank_end(0.1 * std::cos(q[0]), 0.1 * std::sin(q[0]));
  const Eigen::Vector2d coupler_end = crank_end + 0.35 * Eigen::Vector2d(std::cos(q[0] + q[1]), std::sin(q[0] + q[1]));
  const Eigen::Vector2d rocker_end = Eigen::Vector2d(0.4, 0) + 0.3 * Eigen::Vector2d(std::cos(q[2]), std::sin(q[2]));
  EXPECT_LT((coupler_end - rocker_end).norm(), 1e-12) << coupler_end.transpose() << " / " << rocker_end.transpose();
}

}  // namespace
}  // namespace loopsim
