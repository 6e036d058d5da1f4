#include "sim/io/graph_io.hpp"

#include <cmath>
#include <map>

#include "sim/io/json_reader.hpp"
#include "sim/io/mechanism_io.hpp"
#include "sim/model/graph_from_chains.hpp"
#include "sim/io/mechanism_fields.hpp"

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

// The joint that carries a body; its parent is resolved once every body is read.
GraphJoint read_tree_joint(JsonObject o, std::string& parent, double& home) {
  GraphJoint j;
  j.name = o.name("name");
  read_joint_motion(o, j.type, j.origin, j.axis);
  parent = o.name("parent");
  j.actuated = o.boolean("actuated", false);
  home = o.number("home", 0.0);
  if (!(std::abs(home) <= 1e3)) o.fail("home", "must lie within 1e3 (rad or m)");
  if (o.has("range")) {
    const std::vector<double> r = o.numbers("range", 2);
    if (!(r[0] < r[1]) || !(std::abs(r[0]) <= 1e3 && std::abs(r[1]) <= 1e3))
      o.fail("range", "expected [lower, upper] with lower < upper, within 1e3 (rad or m)");
    j.lower = r[0];
    j.upper = r[1];
  }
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
  std::vector<std::string> parents;
  out.home.setZero(static_cast<Eigen::Index>(body_objects.size()));
  for (size_t k = 0; k < body_objects.size(); ++k) {
    JsonObject& bo = body_objects[k];
    GraphBody b = read_graph_body(bo);
    if (!index.emplace(b.name, static_cast<int>(g.bodies.size())).second)
      bo.fail("name", "a second body named '" + b.name + "'");
    g.bodies.push_back(b);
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
