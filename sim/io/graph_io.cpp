#include "sim/io/graph_io.hpp"

#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "sim/io/json_reader.hpp"
#include "sim/io/mechanism_io.hpp"
#include "sim/model/graph_from_chains.hpp"
#include "sim/io/mechanism_fields.hpp"
#include "sim/io/graph_spanning_tree.hpp"

namespace loopsim {
namespace {

struct CutName {
  const char* name;
  CutKind kind;
};
constexpr CutName kCutNames[] = {{"weld", CutKind::Weld},           {"point", CutKind::Point},
                                 {"spherical", CutKind::Point},     {"revolute", CutKind::Revolute},
                                 {"universal", CutKind::Universal}, {"prismatic", CutKind::Prismatic},
                                 {"planar", CutKind::Planar3}};

// "range": [lower, upper] (rad or m), where given.
void read_range(JsonObject& o, double& lower, double& upper) {
  if (!o.has("range")) return;
  const std::vector<double> r = o.numbers("range", 2);
  if (!(r[0] < r[1]) || !(std::abs(r[0]) <= 1e3 && std::abs(r[1]) <= 1e3))
    o.fail("range", "expected [lower, upper] with lower < upper, within 1e3 (rad or m)");
  lower = r[0];
  upper = r[1];
}

// The joint that carries a body; its parent is resolved once every body is read.
GraphJoint read_tree_joint(JsonObject o, std::string& parent, double& home) {
  GraphJoint j;
  j.name = o.name("name");
  read_joint_motion(o, j.type, j.origin, j.axis);
  parent = o.name("parent");
  j.actuated = o.boolean("actuated", false);
  home = o.number("home", 0.0);
  if (!(std::abs(home) <= 1e3)) o.fail("home", "must lie within 1e3 (rad or m)");
  read_range(o, j.lower, j.upper);
  o.finish();
  return j;
}

GraphBody read_graph_body(JsonObject& o) {
  GraphBody b;
  b.name = o.name("name");
  b.mass = o.number("mass");
  if (!(b.mass >= 0.0 && b.mass <= 1e9)) o.fail("mass", "must lie in [0, 1e9] kg, got " + std::to_string(b.mass));
  b.com = o.has("com") ? o.vec3("com") : Eigen::Vector3d::Zero();
  if (o.has("inertia")) b.inertia = read_inertia(o, "inertia");
  return b;
}

// One side of a cut: {"body": NAME, "xyz": [..], "rpy" | "R": ..}.
int read_cut_side(JsonObject o, const std::map<std::string, int>& index, Pose& frame) {
  const std::string body = o.name("body");
  const auto it = index.find(body);
  if (it == index.end()) o.fail("body", "no body named '" + body + "'");
  if (o.has("xyz")) frame.p = o.vec3("xyz");
  frame.R = read_rotation(o);
  o.finish();
  return it->second;
}


// --- the joint graph ("joints": each joint joins a parent and a child body) ---

Pose compose(const Pose& a, const Pose& b) { return Pose{a.R * b.R, a.R * b.p + a.p}; }
Pose inverse(const Pose& a) { return Pose{a.R.transpose(), -(a.R.transpose() * a.p)}; }
// A frame turned so that its z axis is `axis` (unit).
Pose z_along(const Eigen::Vector3d& axis) {
  return Pose{Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix(),
              Eigen::Vector3d::Zero()};
}

enum class JointKind { Revolute, Prismatic, Spherical, Universal, Fixed };
struct JointKindName {
  const char* name;
  JointKind kind;
};
constexpr JointKindName kJointKinds[] = {{"revolute", JointKind::Revolute},
                                         {"prismatic", JointKind::Prismatic},
                                         {"spherical", JointKind::Spherical},
                                         {"universal", JointKind::Universal},
                                         {"fixed", JointKind::Fixed}};

struct FileJoint {
  std::string name, type;
  JointKind kind = JointKind::Revolute;
  int parent = 0, child = 0;
  Pose origin, child_frame;  // the joint frame in the parent's and in the child's body frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ(), axis2 = Eigen::Vector3d::UnitX();
  bool actuated = false;
  double home = 0.0;
  double lower = -INFINITY, upper = INFINITY;  // "range"
  bool carries() const { return kind == JointKind::Revolute || kind == JointKind::Prismatic; }
};

int joint_body(JsonObject& o, const std::string& key, const std::map<std::string, int>& index) {
  const std::string body = o.name(key);
  const auto it = index.find(body);
  if (it == index.end()) o.fail(key, "no body named '" + body + "'");
  return it->second;
}

Eigen::Vector3d unit_axis(JsonObject& o, const std::string& key) {
  Eigen::Vector3d a = o.vec3(key);
  const double n = a.norm();
  if (!(n > 1e-12)) o.fail(key, "zero axis");
  if (!(std::abs(n - 1.0) <= 1e-9)) o.fail(key, "axis must be a unit vector (norm " + std::to_string(n) + ")");
  return a / n;
}

FileJoint read_graph_joint(JsonObject& o, const std::map<std::string, int>& index) {
  FileJoint j;
  j.name = o.name("name");
  j.type = o.string("type");
  bool known = false;
  for (const JointKindName& k : kJointKinds)
    if (j.type == k.name) {
      j.kind = k.kind;
      known = true;
    }
  if (!known) o.fail("type", "unknown joint type '" + j.type + "' (revolute, prismatic, spherical, universal, fixed)");
  j.parent = joint_body(o, "parent", index);
  j.child = joint_body(o, "child", index);
  if (j.parent == j.child)
    o.fail("child", "the joint joins body '" + o.name("child") + "' to itself");
  if (o.has("origin")) j.origin = read_pose(o.object("origin"), "xyz");
  if (o.has("child_frame")) j.child_frame = read_pose(o.object("child_frame"), "xyz");
  if (j.carries()) {
    j.axis = unit_axis(o, "axis");
    j.actuated = o.boolean("actuated", false);
    j.home = o.number("home", 0.0);
    if (!(std::abs(j.home) <= 1e3)) o.fail("home", "must lie within 1e3 (rad or m)");
    read_range(o, j.lower, j.upper);
  } else {
    for (const char* key : {"actuated", "home", "range"})
      if (o.has(key)) o.fail(key, "a " + j.type + " joint is always a cut: it has no coordinate");
    if (j.kind == JointKind::Universal) {
      j.axis = unit_axis(o, "axis");
      j.axis2 = unit_axis(o, "axis2");
      if (!(std::abs(j.axis.dot(j.axis2)) <= 1e-9)) o.fail("axis2", "must be orthogonal to axis");
    } else if (o.has("axis")) {
      o.fail("axis", "a " + j.type + " joint has no axis");
    }
  }
  o.finish();
  return j;
}

// The cut that joint j makes: frame a on the parent, frame b on the child,
// each the joint frame (turned so that z is the axis where the closure holds
// an axis), re-expressed in the body frames the tree gives (frame[body]: the
// tree's frame of the body in the file's).
GraphCut joint_cut(const FileJoint& j, const std::vector<Pose>& frame) {
  GraphCut c;
  c.name = j.name;
  c.body_a = j.parent;
  c.body_b = j.child;
  Pose turn_a, turn_b;
  switch (j.kind) {
    case JointKind::Revolute: c.kind = CutKind::Revolute; turn_a = turn_b = z_along(j.axis); break;
    case JointKind::Prismatic: c.kind = CutKind::Prismatic; turn_a = turn_b = z_along(j.axis); break;
    case JointKind::Spherical: c.kind = CutKind::Point; break;
    case JointKind::Universal:
      c.kind = CutKind::Universal;
      turn_a = z_along(j.axis);
      turn_b = z_along(j.axis2);
      break;
    case JointKind::Fixed: c.kind = CutKind::Weld; break;
  }
  c.frame_a = compose(inverse(frame[static_cast<size_t>(j.parent)]), compose(j.origin, turn_a));
  c.frame_b = compose(inverse(frame[static_cast<size_t>(j.child)]), compose(j.child_frame, turn_b));
  return c;
}

// The mechanism of a joint graph: the tree that choose_spanning_tree picks,
// every body in the frame of the joint that carries it (its com, inertia and
// the frames of the file's loops re-expressed there), a cut per other joint.
void build_joint_graph(JsonObject& root, std::vector<JsonObject>& joint_objects, GraphFile& out) {
  GraphMechanism& g = out.mechanism;
  std::map<std::string, int> index;
  for (size_t b = 0; b < g.bodies.size(); ++b) index.emplace(g.bodies[b].name, static_cast<int>(b));
  std::vector<FileJoint> joints;
  std::map<std::string, size_t> names;
  for (JsonObject& jo : joint_objects) {
    joints.push_back(read_graph_joint(jo, index));
    if (!names.emplace(joints.back().name, joints.size() - 1).second)
      jo.fail("name", "a second joint named '" + joints.back().name + "'");
  }
  for (size_t c = 0; c < g.cuts.size(); ++c)
    if (names.count(g.cuts[c].name))
      root.fail("loops[" + std::to_string(c) + "].name", "a joint is named '" + g.cuts[c].name + "' too");
  std::vector<GraphEdge> edges;
  for (const FileJoint& j : joints) edges.push_back(GraphEdge{j.parent, j.child, j.carries(), j.actuated});
  const int nb = static_cast<int>(g.bodies.size());
  const SpanningTree t = choose_spanning_tree(nb, edges);
  for (int b = 1; b < nb; ++b)
    if (t.depth[static_cast<size_t>(b)] < 0)
      root.fail("joints", "no chain of revolute or prismatic joints reaches body '" + g.bodies[static_cast<size_t>(b)].name +
                              "' from the ground");
  std::vector<std::string> loop_names;
  const auto loop_of = [&](int cut) {
    std::vector<std::string> loop;
    for (int e : tree_loop(t, edges, cut)) loop.push_back(joints[static_cast<size_t>(e)].name);
    return loop;
  };
  for (int e : t.cuts)
    if (joints[static_cast<size_t>(e)].actuated) {
      std::string loop;
      for (const std::string& n : loop_of(e)) loop += " " + n;
      joint_objects[static_cast<size_t>(e)].fail(
          "actuated", "every other joint of its loop (" + loop.substr(1) +
                          ") is actuated too, so one actuated joint must be a cut, and a cut has no coordinate");
    }
  for (int e : t.cuts)
    if (std::isfinite(joints[static_cast<size_t>(e)].lower))
      joint_objects[static_cast<size_t>(e)].fail(
          "range", "the joint closes a loop (it is cut), so it has no coordinate to bound; give the range to another "
                   "joint of the loop, or make this one actuated to keep it in the tree");
  // frame[b]: the frame of the joint that carries body b, on b, in b's file frame.
  std::vector<Pose> frame(static_cast<size_t>(nb));
  for (int b = 1; b < nb; ++b) {
    const int e = t.carrier[static_cast<size_t>(b)];
    const FileJoint& j = joints[static_cast<size_t>(e)];
    frame[static_cast<size_t>(b)] = t.reversed[static_cast<size_t>(e)] ? j.origin : j.child_frame;
  }
  for (int b = 1; b < nb; ++b) {
    GraphBody& body = g.bodies[static_cast<size_t>(b)];
    const Pose& f = frame[static_cast<size_t>(b)];
    body.com = f.R.transpose() * (body.com - f.p);
    body.inertia = f.R.transpose() * body.inertia * f.R;
  }
  for (GraphCut& c : g.cuts) {
    c.frame_a = compose(inverse(frame[static_cast<size_t>(c.body_a)]), c.frame_a);
    c.frame_b = compose(inverse(frame[static_cast<size_t>(c.body_b)]), c.frame_b);
  }
  std::vector<GraphCut> cuts;
  std::vector<double> home;
  for (size_t e = 0; e < joints.size(); ++e) {
    const FileJoint& j = joints[e];
    if (!t.in_tree[e]) {
      cuts.push_back(joint_cut(j, frame));
      out.chosen_cuts.push_back(ChosenCut{j.name, j.type, j.carries(), loop_of(static_cast<int>(e))});
      continue;
    }
    GraphJoint gj;
    gj.name = j.name;
    gj.type = j.kind == JointKind::Prismatic ? JointType::Prismatic : JointType::Revolute;
    gj.actuated = j.actuated;
    gj.lower = j.lower;  // the coordinate keeps the file's sign either way round
    gj.upper = j.upper;
    if (!t.reversed[e]) {  // the child body moves by q from the joint frame on the parent
      gj.parent = j.parent;
      gj.child = j.child;
      gj.origin = compose(inverse(frame[static_cast<size_t>(j.parent)]), j.origin);
      gj.axis = j.axis;
    } else {  // the file's parent hangs from its child: the same q about (along) the opposite axis
      gj.parent = j.child;
      gj.child = j.parent;
      gj.origin = compose(inverse(frame[static_cast<size_t>(j.child)]), j.child_frame);
      gj.axis = -j.axis;
    }
    g.joints.push_back(gj);
    home.push_back(j.home);
  }
  cuts.insert(cuts.end(), g.cuts.begin(), g.cuts.end());
  g.cuts = cuts;
  out.home = Eigen::Map<const Eigen::VectorXd>(home.data(), static_cast<Eigen::Index>(home.size()));
  out.joint_graph = true;
}

}  // namespace

bool is_graph_mechanism(const nlohmann::json& j) { return j.is_object() && j.contains("bodies") && !j.contains("chains"); }

bool parse_cut_kind(const std::string& name, CutKind& kind) {
  for (const CutName& c : kCutNames)
    if (name == c.name) {
      kind = c.kind;
      return true;
    }
  return false;
}

const char* cut_kind_name(CutKind kind) {
  for (const CutName& c : kCutNames)
    if (c.kind == kind) return c.name;
  return "?";
}

GraphFile read_graph_file(const nlohmann::json& j, const std::string& file) {
  JsonObject o(j, file, "");
  GraphFile out;
  GraphMechanism& g = out.mechanism;
  g.name = o.name("name");
  o.string("note", "");
  GraphBody ground;
  ground.name = o.has("ground") ? o.name("ground") : "ground";
  g.bodies.push_back(ground);
  std::map<std::string, int> index{{ground.name, 0}};
  std::vector<JsonObject> body_objects = o.objects("bodies");
  if (body_objects.empty()) o.fail("bodies", "no body: a mechanism needs at least one moving body");
  const bool joint_graph = o.has("joints");
  std::vector<std::string> parents;
  if (!joint_graph) out.home.setZero(static_cast<Eigen::Index>(body_objects.size()));
  for (size_t k = 0; k < body_objects.size(); ++k) {
    JsonObject& bo = body_objects[k];
    GraphBody b = read_graph_body(bo);
    if (!index.emplace(b.name, static_cast<int>(g.bodies.size())).second)
      bo.fail("name", "a second body named '" + b.name + "'");
    g.bodies.push_back(b);
    if (joint_graph) {
      if (bo.has("joint")) bo.fail("joint", "a file with a top-level \"joints\" array names the joints there");
      bo.finish();
      continue;
    }
    parents.emplace_back();
    GraphJoint joint = read_tree_joint(bo.object("joint"), parents.back(), out.home[static_cast<Eigen::Index>(k)]);
    joint.child = static_cast<int>(k) + 1;
    g.joints.push_back(joint);
    bo.finish();
  }
  std::map<std::string, int> joint_names;
  for (size_t k = 0; k < g.joints.size(); ++k) {
    const auto it = index.find(parents[k]);
    if (it == index.end()) body_objects[k].object("joint").fail("parent", "no body named '" + parents[k] + "'");
    g.joints[k].parent = it->second;
    if (!joint_names.emplace(g.joints[k].name, static_cast<int>(k)).second)
      body_objects[k].object("joint").fail("name", "a second joint named '" + g.joints[k].name + "'");
  }
  std::vector<JsonObject> joint_objects;
  if (joint_graph) {
    joint_objects = o.objects("joints");
    if (joint_objects.empty()) o.fail("joints", "no joint: every body needs a joint towards the ground");
  }
  if (o.has("loops")) {
    for (JsonObject& lo : o.objects("loops")) {
      GraphCut c;
      c.name = lo.name("name");
      const std::string kind = lo.string("closes");
      if (!parse_cut_kind(kind, c.kind))
        lo.fail("closes", "unknown closure '" + kind + "' (weld, point, spherical, revolute, universal, prismatic, planar)");
      c.body_a = read_cut_side(lo.object("a"), index, c.frame_a);
      c.body_b = read_cut_side(lo.object("b"), index, c.frame_b);
      if (c.body_a == c.body_b) lo.fail("b", "closes body '" + g.bodies[c.body_a].name + "' onto itself");
      lo.finish();
      g.cuts.push_back(c);
    }
  }
  if (joint_graph) build_joint_graph(o, joint_objects, out);
  o.finish();
  try {
    validate(g);
  } catch (const InputError& e) {
    throw InputError(file + ": " + e.what());
  }
  return out;
}

GraphMechanism read_graph_mechanism(const nlohmann::json& j, const std::string& file) {
  return read_graph_file(j, file).mechanism;
}

GraphFile graph_file_from_chains(const MechanismDesc& m) {
  GraphFile f;
  f.mechanism = graph_from_chains(m);
  const ChainGraphIndex ix = chain_graph_index(m);
  f.home.setZero(f.mechanism.coordinates());
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    for (size_t j = 0; j < c.joints.size(); ++j) f.home[ix.chain_joint(static_cast<int>(r), static_cast<int>(j))] = c.joints[j].seed;
    GraphCut target;
    target.name = c.name + "/home";
    target.kind = m.task == TaskSpace::Planar ? CutKind::Planar3 : CutKind::Weld;
    target.body_a = 0;
    target.frame_a = m.home;
    target.body_b = ix.chain_joint(static_cast<int>(r), static_cast<int>(c.joints.size()) - 1) + 1;
    target.frame_b = c.platform_frame;
    f.home_targets.push_back(target);
  }
  return f;
}

bool runs_on_general_path(const nlohmann::json& j, const std::string& path) {
  if (is_graph_mechanism(j)) return true;
  try {
    return !fully_parallel_problem(read_chain_mechanism(j, path)).empty();
  } catch (const InputError&) {
    return false;  // the chain loader names the error
  }
}

GraphFile load_graph_file(const std::string& path) {
  const nlohmann::json j = JsonObject::parse_file(path);
  if (is_graph_mechanism(j)) return read_graph_file(j, path);
  return graph_file_from_chains(read_chain_mechanism(j, path));
}

GraphMechanism load_graph_mechanism(const std::string& path) { return load_graph_file(path).mechanism; }

const char* cut_row_name(CutKind kind, int row) {
  static const char* const kPoint[] = {"x", "y", "z"};
  static const char* const kRot[] = {"rot x", "rot y", "rot z"};
  switch (kind) {
    case CutKind::Weld: return row < 3 ? kPoint[row] : kRot[row - 3];
    case CutKind::Point: return kPoint[row];
    case CutKind::Revolute: return row < 3 ? kPoint[row] : row == 3 ? "x_a.z_b" : "y_a.z_b";
    case CutKind::Universal: return row < 3 ? kPoint[row] : "z_a.z_b";
    case CutKind::Prismatic: return row < 2 ? kPoint[row] : kRot[row - 2];
    case CutKind::Planar3: return row < 2 ? kPoint[row] : "rot z";
  }
  return "?";
}

}  // namespace loopsim
