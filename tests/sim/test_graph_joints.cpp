// A graph mechanism written as a joint graph (sim/io/graph_io.hpp, "joints"):
// loopsim chooses the cuts, and the mechanism moves as the hand-cut tree of
// the same bodies does, whichever tree it chooses and wherever the bodies'
// frames sit; the cuts are as documented; an actuated joint stays a tree
// joint where a passive one can be cut; bad input is a one-line error naming
// the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <random>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "sim/algorithm/graph_dynamics.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/model/error.hpp"

namespace loopsim {
namespace {

using nlohmann::json;

json asset(const std::string& name) {
  std::ifstream in(std::string(LOOPSIM_ASSETS) + "/mechanisms/" + name + ".json");
  return json::parse(in);
}

Pose pose_of(const json& o) {
  Pose p;
  if (o.contains("xyz")) p.p = Eigen::Vector3d(o["xyz"][0], o["xyz"][1], o["xyz"][2]);
  if (o.contains("rpy"))
    p.R = (Eigen::AngleAxisd(o["rpy"][2].get<double>(), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(o["rpy"][1].get<double>(), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(o["rpy"][0].get<double>(), Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
  if (o.contains("R"))
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.R(r, c) = o["R"][3 * r + c];
  return p;
}

json json_of(const Pose& p) {
  json R = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(p.R(r, c));
  return {{"xyz", {p.p[0], p.p[1], p.p[2]}}, {"R", R}};
}

Pose compose(const Pose& a, const Pose& b) { return Pose{a.R * b.R, a.R * b.p + a.p}; }
Pose inverse(const Pose& a) { return Pose{a.R.transpose(), -(a.R.transpose() * a.p)}; }
json frame_field(const json& o, const char* key) { return o.contains(key) ? o[key] : json::object(); }

// A hand-cut tree file as a joint graph of the same bodies: each body's
// joint, then each loop as the joint it closes (a revolute cut as a pin
// about its z axes, a point as a ball, a universal as a cross with axis z_a
// on a and axis2 x in the joint frame, turned onto b's z).
json as_joint_graph(const json& tree) {
  json out = tree;
  out.erase("loops");
  out["joints"] = json::array();
  for (json& b : out["bodies"]) {
    json j = b["joint"];
    b.erase("joint");
    j["child"] = b["name"];
    out["joints"].push_back(j);
  }
  for (const json& l : tree.value("loops", json::array())) {
    json j{{"name", l["name"]}, {"parent", l["a"]["body"]}, {"child", l["b"]["body"]}};
    json a = l["a"], b = l["b"];
    a.erase("body");
    b.erase("body");
    const std::string closes = l["closes"];
    j["origin"] = a;
    j["child_frame"] = b;
    if (closes == "revolute") {
      j["type"] = "revolute";
      j["axis"] = {0, 0, 1};
    } else if (closes == "point" || closes == "spherical") {
      j["type"] = "spherical";
    } else if (closes == "universal") {
      j["type"] = "universal";
      j["axis"] = {0, 0, 1};
      j["axis2"] = {1, 0, 0};
      const Pose z_to_x{Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero()};
      j["child_frame"] = json_of(compose(pose_of(b), inverse(z_to_x)));
    } else {
      throw std::runtime_error("no joint for a '" + closes + "' loop");
    }
    out["joints"].push_back(j);
  }
  return out;
}

// Body `name`'s frame moved to `to` (given in its old frame): its com,
// inertia and every joint frame on it re-expressed, the mechanism unchanged.
void move_body_frame(json& graph, const std::string& name, const Pose& to) {
  for (json& b : graph["bodies"])
    if (b["name"] == name) {
      const Eigen::Vector3d c =
          b.contains("com") ? Eigen::Vector3d(b["com"][0], b["com"][1], b["com"][2]) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d com = to.R.transpose() * (c - to.p);
      b["com"] = {com[0], com[1], com[2]};
      Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
      const json& v = b.value("inertia", json::array({0, 0, 0}));
      if (v.size() == 3) I.diagonal() << v[0], v[1], v[2];
      else I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
      I = (to.R.transpose() * I * to.R).eval();
      b["inertia"] = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
    }
  for (json& j : graph["joints"]) {
    if (j["parent"] == name) j["origin"] = json_of(compose(inverse(to), pose_of(frame_field(j, "origin"))));
    if (j["child"] == name) j["child_frame"] = json_of(compose(inverse(to), pose_of(frame_field(j, "child_frame"))));
  }
}

// Body frames moved by move_body_frame: each new frame in the old one.
using Moves = std::map<std::string, Pose>;

// Every body's frame moved by a pose drawn from rng.
Moves move_every_body_frame(json& graph, std::mt19937& rng) {
  Moves moves;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const json& b : json(graph["bodies"])) {
    const Eigen::Vector3d w(u(rng), u(rng), u(rng));
    const Pose to{Eigen::AngleAxisd(2.0 * w.norm(), w.normalized()).toRotationMatrix(),
                  Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.2};
    move_body_frame(graph, b["name"], to);
    moves[b["name"]] = to;
  }
  return moves;
}

// The coordinate of file joint j between bodies at file-frame world poses
// T_p (its parent) and T_c (its child): the joint frame on the child is the
// one on the parent moved by q.
double joint_coordinate(const json& j, const Pose& T_p, const Pose& T_c) {
  const Pose M = compose(compose(inverse(compose(T_p, pose_of(frame_field(j, "origin")))), T_c),
                         pose_of(frame_field(j, "child_frame")));
  const Eigen::Vector3d axis(j["axis"][0], j["axis"][1], j["axis"][2]);
  if (j["type"] == "prismatic") return axis.dot(M.p);
  const Eigen::Matrix3d S = 0.5 * (M.R - M.R.transpose());
  return std::atan2(axis.dot(Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0))), 0.5 * (M.R.trace() - 1.0));
}

int joint_index(const GraphMechanism& g, const std::string& name) {
  for (size_t k = 0; k < g.joints.size(); ++k)
    if (g.joints[k].name == name) return static_cast<int>(k);
  return -1;
}

// A mechanism partitioned at its home guess and closed there.
struct Assembled {
  GraphFile f;
  GraphData d;
  Eigen::VectorXd q;
  explicit Assembled(GraphFile file) : f(std::move(file)), d(make_graph_data(f.mechanism)), q(f.home) {
    partition(q);
    EXPECT_TRUE(graph_close_loops(f.mechanism, d, q).converged) << f.mechanism.name;
  }
  void partition(const Eigen::VectorXd& at) {
    graph_positions(f.mechanism, d, at);
    graph_constraints(f.mechanism, d, false);
    graph_constraint_rank(d);
    d.partitioned = false;
    graph_partition(f.mechanism, d);
  }
};

const Eigen::Vector3d kGravity(0.3, -9.81, 0.7);

// Forward dynamics of the joint graph against the hand-cut tree at closed
// poses near home, random rates of the independent joints and random
// actuator efforts: every joint that is a tree joint of both has the same
// coordinate, rate and acceleration. The largest acceleration difference,
// relative to max(1, |qdd|); `matched` counts the joints compared. `moves`:
// the joint graph's body frames in the tree file's.
double dynamics_difference(const json& tree, const json& joints, int& matched, const Moves& moves = {}) {
  Assembled H(read_graph_file(tree, "tree.json"));
  const GraphFile jf = read_graph_file(joints, "joints.json");
  const GraphMechanism& gh = H.f.mechanism;
  const GraphMechanism& gj = jf.mechanism;
  GraphData dj = make_graph_data(gj);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd q = H.q;
    for (int j : H.d.indep) q[j] += 0.2 * u(rng);
    EXPECT_TRUE(graph_close_loops(gh, H.d, q).converged);
    Eigen::VectorXd qd_a(H.d.dof), tau = Eigen::VectorXd::Zero(H.d.n);
    for (int k = 0; k < H.d.dof; ++k) qd_a[k] = u(rng);
    for (int k = 0; k < H.d.n; ++k)
      if (gh.joints[k].actuated) tau[k] = u(rng);
    graph_forward_dynamics(gh, H.d, kGravity, q, qd_a, tau);
    const Eigen::VectorXd qd = H.d.G * qd_a, qdd = H.d.qdd;
    // the joint graph's coordinates from the tree's body poses (the same bodies, in file order)
    std::vector<Pose> T(gh.bodies.size());
    for (size_t b = 1; b < T.size(); ++b) {
      T[b] = Pose{H.d.R[b], H.d.p[b]};
      if (const auto m = moves.find(gh.bodies[b].name); m != moves.end()) T[b] = compose(T[b], m->second);
    }
    std::map<std::string, int> body;
    for (size_t b = 0; b < gh.bodies.size(); ++b) body[gh.bodies[b].name] = static_cast<int>(b);
    Eigen::VectorXd q_j(gj.coordinates()), tau_j = Eigen::VectorXd::Zero(gj.coordinates());
    for (int k = 0; k < gj.coordinates(); ++k) {
      for (const json& fj : joints["joints"])
        if (fj["name"] == gj.joints[k].name)
          q_j[k] = joint_coordinate(fj, T[body.at(fj["parent"])], T[body.at(fj["child"])]);
      const int h = joint_index(gh, gj.joints[k].name);
      if (h >= 0) tau_j[k] = tau[h];
    }
    graph_positions(gj, dj, q_j);
    graph_constraints(gj, dj, false);
    EXPECT_LT(dj.phi.cwiseAbs().maxCoeff(), 1e-12) << "the tree's pose closes the joint graph's loops";
    graph_constraint_rank(dj);
    dj.partitioned = false;
    graph_partition(gj, dj);
    Eigen::VectorXd qd_aj(dj.dof);
    for (int k = 0; k < dj.dof; ++k) {
      const int h = joint_index(gh, gj.joints[dj.indep[k]].name);
      EXPECT_GE(h, 0) << gj.joints[dj.indep[k]].name << " is independent but not a tree joint of the hand-cut file";
      qd_aj[k] = h >= 0 ? qd[h] : 0.0;
    }
    graph_forward_dynamics(gj, dj, kGravity, q_j, qd_aj, tau_j);
    const Eigen::VectorXd qd_j = dj.G * qd_aj;
    const double scale = std::max(1.0, qdd.cwiseAbs().maxCoeff());
    matched = 0;
    for (int k = 0; k < gj.coordinates(); ++k) {
      const int h = joint_index(gh, gj.joints[k].name);
      if (h < 0) continue;
      ++matched;
      EXPECT_NEAR(std::remainder(q_j[k] - q[h], 2 * M_PI), 0.0, 1e-12) << gj.joints[k].name;
      EXPECT_NEAR(qd_j[k], qd[h], 1e-12 * std::max(1.0, qd.cwiseAbs().maxCoeff())) << gj.joints[k].name;
      worst = std::max(worst, std::abs(dj.qdd[k] - qdd[h]) / scale);
    }
  }
  return worst;
}

std::vector<std::string> chosen(const GraphFile& f) {
  std::vector<std::string> names;
  for (const ChosenCut& c : f.chosen_cuts) names.push_back(c.joint);
  return names;
}

TEST(JointGraph, TheFourBarExampleIsTheHandCutFourBar) {
  const GraphFile f = load_graph_file(std::string(LOOPSIM_ASSETS) + "/mechanisms/four_bar_joints.json");
  const GraphFile h = load_graph_file(std::string(LOOPSIM_ASSETS) + "/mechanisms/four_bar.json");
  EXPECT_TRUE(f.joint_graph);
  EXPECT_FALSE(h.joint_graph);
  ASSERT_EQ(chosen(f), std::vector<std::string>{"rocker.pin"});
  EXPECT_EQ(f.chosen_cuts[0].loop, (std::vector<std::string>{"coupler.pin", "crank.pin", "rocker.base"}));
  EXPECT_EQ(f.chosen_cuts[0].type, "revolute");
  const GraphMechanism &g = f.mechanism, &r = h.mechanism;
  ASSERT_EQ(g.joints.size(), r.joints.size());
  ASSERT_EQ(g.cuts.size(), 1u);
  EXPECT_EQ(g.cuts[0].kind, CutKind::Revolute);
  EXPECT_EQ(f.home, h.home);
  // the rocker's frame sits at its middle in the file; the mechanism's is at its base pin
  for (size_t b = 0; b < g.bodies.size(); ++b) {
    EXPECT_LT((g.bodies[b].com - r.bodies[b].com).norm(), 1e-15) << g.bodies[b].name;
    EXPECT_LT((g.bodies[b].inertia - r.bodies[b].inertia).norm(), 1e-15) << g.bodies[b].name;
  }
  for (size_t k = 0; k < g.joints.size(); ++k) {
    EXPECT_EQ(g.joints[k].name, r.joints[k].name);
    EXPECT_EQ(g.joints[k].parent, r.joints[k].parent);
    EXPECT_EQ(g.joints[k].child, r.joints[k].child);
    EXPECT_EQ(g.joints[k].actuated, r.joints[k].actuated);
    EXPECT_LT((g.joints[k].origin.p - r.joints[k].origin.p).norm(), 1e-15);
  }
  EXPECT_LT((g.cuts[0].frame_a.p - r.cuts[0].frame_a.p).norm(), 1e-15);
  EXPECT_LT((g.cuts[0].frame_b.p - r.cuts[0].frame_b.p).norm(), 1e-15);
}

struct Example {
  const char* file;
  std::vector<std::string> cuts;            // chosen with the joints in the file's order
  std::vector<std::string> reversed_cuts;   // with the joints in the opposite order
};

// The shipped hand-cut examples written as joint graphs, in the file's joint
// order and in the opposite one (another tree where the loops have a choice),
// each with its bodies' frames where the file has them and moved at random:
// the same accelerations on every shared tree joint, to 1e-12.
TEST(JointGraph, TheExamplesMoveAsTheirHandCutTreesWhicheverTreeAndFrames) {
  const std::vector<Example> examples = {
      {"four_bar", {"rocker.pin"}, {"coupler.pin"}},
      {"five_bar", {"tool.pin"}, {"tool.pin"}},
      {"knee_leg", {}, {}},
      {"planar_3rrr_redundant", {}, {}},
      {"delta", {}, {}},
      {"translational_3ruu", {}, {}},
  };
  for (const Example& e : examples) {
    const json tree = asset(e.file);
    for (bool reversed : {false, true})
      for (bool moved : {false, true}) {
        json joints = as_joint_graph(tree);
        if (reversed) std::reverse(joints["joints"].begin(), joints["joints"].end());
        std::mt19937 rng(11);
        const Moves moves = moved ? move_every_body_frame(joints, rng) : Moves{};
        const GraphFile f = read_graph_file(joints, "joints.json");
        const std::vector<std::string>& expected = reversed ? e.reversed_cuts : e.cuts;
        if (!expected.empty()) EXPECT_EQ(chosen(f), expected) << e.file << (reversed ? " reversed" : "");
        int matched = 0;
        const double diff = dynamics_difference(tree, joints, matched, moves);
        std::string cuts;
        for (const std::string& c : chosen(f)) cuts += " " + c;
        std::printf("%-22s %-8s %-6s cuts%s: %d shared joints, largest relative qdd difference %.3g\n", e.file,
                    reversed ? "reversed" : "in order", moved ? "moved" : "file", cuts.c_str(), matched, diff);
        EXPECT_LT(diff, 1e-12) << e.file;
        EXPECT_GT(matched, 0);
      }
  }
}


json four_bar_joints() {
  std::ifstream in(std::string(LOOPSIM_ASSETS) + "/mechanisms/four_bar_joints.json");
  return json::parse(in);
}

// The crank passive and the rocker pin actuated: breadth first would cut the
// rocker pin (as above); it stays a tree joint (carrying the coupler from the
// rocker) and the coupler pin is cut.
TEST(JointGraph, AnActuatedJointIsNotCutWhereAPassiveOneCanBe) {
  json j = four_bar_joints();
  j["joints"][0].erase("actuated");
  j["joints"][3]["actuated"] = true;
  const GraphFile f = read_graph_file(j, "joints.json");
  EXPECT_EQ(chosen(f), std::vector<std::string>{"coupler.pin"});
  const int pin = joint_index(f.mechanism, "rocker.pin");
  ASSERT_GE(pin, 0);
  EXPECT_TRUE(f.mechanism.joints[pin].actuated);
  EXPECT_EQ(f.mechanism.bodies[f.mechanism.joints[pin].child].name, "coupler");
  EXPECT_EQ(f.mechanism.joints[pin].axis, Eigen::Vector3d(0, 0, -1)) << "the same q, turned the other way";
  // the hand-cut four-bar with that pin actuated, as a joint graph, the same
  json tree = asset("four_bar");
  tree["bodies"][0]["joint"].erase("actuated");
  json graph = as_joint_graph(tree);
  graph["joints"][3]["actuated"] = true;
  EXPECT_EQ(chosen(read_graph_file(graph, "joints.json")), std::vector<std::string>{"coupler.pin"});
}

TEST(JointGraph, ALoopOfActuatedJointsOnlyIsRefused) {
  json j = four_bar_joints();
  for (json& joint : j["joints"]) joint["actuated"] = true;
  try {
    read_graph_file(j, "joints.json");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("field 'joints[3].actuated'"), std::string::npos) << e.what();
  }
}

TEST(JointGraph, TheCutsDoNotDependOnTheOrderOfTheBodies) {
  json j = as_joint_graph(asset("delta"));
  const std::vector<std::string> before = chosen(read_graph_file(j, "joints.json"));
  std::reverse(j["bodies"].begin(), j["bodies"].end());
  EXPECT_EQ(chosen(read_graph_file(j, "joints.json")), before);
  EXPECT_EQ(before.size(), 5u) << "the five balls";
}

// Each edit of the four-bar joint graph is refused with one line naming `field`.
void expect_refused(const std::function<void(json&)>& edit, const std::string& field, const std::string& why) {
  json j = four_bar_joints();
  edit(j);
  try {
    read_graph_file(j, "f.json");
    ADD_FAILURE() << "accepted; expected an error naming " << field;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("f.json: field '" + field + "'"), std::string::npos) << what;
    EXPECT_NE(what.find(why), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

TEST(JointGraph, BadInputNamesTheField) {
  expect_refused([](json& j) { j["bodies"].push_back({{"name", "loose"}, {"mass", 1.0}}); }, "joints",
                 "reaches body 'loose'");
  expect_refused(
      [](json& j) {
        j["bodies"].push_back({{"name", "ball"}, {"mass", 1.0}});
        j["joints"].push_back({{"name", "socket"}, {"type", "spherical"}, {"parent", "coupler"}, {"child", "ball"}});
      },
      "joints", "reaches body 'ball'");
  expect_refused([](json& j) { j["joints"][1]["parent"] = "crankk"; }, "joints[1].parent", "no body named 'crankk'");
  expect_refused([](json& j) { j["joints"][2]["child"] = "ground"; }, "joints[2].child", "to itself");
  expect_refused([](json& j) { j["joints"][2]["name"] = "crank.pin"; }, "joints[2].name", "a second joint");
  expect_refused([](json& j) { j["joints"][0]["type"] = "ball"; }, "joints[0].type", "unknown joint type");
  expect_refused([](json& j) { j["joints"][0]["axis"] = {0, 0, 2}; }, "joints[0].axis", "unit vector");
  expect_refused([](json& j) { j["joints"][0].erase("axis"); }, "joints[0].axis", "missing");
  expect_refused([](json& j) { j["bodies"][1]["joint"] = j["joints"][1]; }, "bodies[1].joint", "\"joints\"");
  expect_refused([](json& j) { j["joints"] = json::array(); }, "joints", "no joint");
  expect_refused([](json& j) { j["joints"][3]["colour"] = "red"; }, "joints[3].colour", "unknown field");
  expect_refused(
      [](json& j) {
        j["joints"][3]["type"] = "spherical";
        j["joints"][3].erase("axis");
        j["joints"][3]["actuated"] = true;
      },
      "joints[3].actuated", "always a cut");
  expect_refused([](json& j) { j["joints"][3]["type"] = "spherical"; }, "joints[3].axis", "no axis");
  expect_refused(
      [](json& j) {
        j["joints"][3]["type"] = "universal";
        j["joints"][3]["axis2"] = {0.1, 0, 0.995};
      },
      "joints[3].axis2", "unit vector");
  expect_refused(
      [](json& j) {
        j["joints"][3]["type"] = "universal";
        j["joints"][3]["axis2"] = {0.6, 0, 0.8};
      },
      "joints[3].axis2", "orthogonal");
  expect_refused(
      [](json& j) {
        j["loops"] = {{{"name", "rocker.pin"}, {"closes", "point"}, {"a", {{"body", "crank"}}}, {"b", {{"body", "rocker"}}}}};
      },
      "loops[0].name", "a joint is named");
}

}  // namespace
}  // namespace loopsim
