#include "sim/io/mechanism_io.hpp"

#include <cmath>
#include <map>

#include <Eigen/Eigenvalues>

#include "sim/model/error.hpp"
#include "sim/io/graph_io.hpp"
#include "sim/io/json_reader.hpp"
#include "sim/io/mechanism_fields.hpp"

namespace loopsim {

Pose read_pose(JsonObject o, const char* position_key) {
  Pose X;
  if (o.has(position_key)) X.p = o.vec3(position_key);
  X.R = read_rotation(o);
  o.finish();
  return X;
}

Eigen::Matrix3d read_inertia(JsonObject& o, const std::string& key) {
  const auto v = o.numbers(key);
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  if (v.size() == 3) {
    I.diagonal() << v[0], v[1], v[2];
  } else if (v.size() == 6) {  // Ixx Iyy Izz Ixy Ixz Iyz
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  } else {
    o.fail(key, "expected 3 principal moments or 6 components (Ixx Iyy Izz Ixy Ixz Iyz)");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (!(ev.minCoeff() >= 0.0)) o.fail(key, "inertia tensor is not positive semi-definite");
  // triangle inequality of principal moments (physical rigid body)
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9)) o.fail(key, "principal moments violate the triangle inequality");
  return I;
}

void read_joint_motion(JsonObject& o, JointType& type, Pose& origin, Eigen::Vector3d& axis) {
  const std::string t = o.string("type");
  if (t == "revolute") type = JointType::Revolute;
  else if (t == "prismatic") type = JointType::Prismatic;
  else o.fail("type", "unknown joint type '" + t + "' (revolute, prismatic)");
  if (o.has("origin")) origin = read_pose(o.object("origin"), "xyz");
  axis = o.vec3("axis");
  const double n = axis.norm();
  if (!(n > 1e-12)) o.fail("axis", "zero axis");
  if (!(std::abs(n - 1.0) <= 1e-9)) o.fail("axis", "axis must be a unit vector (norm " + std::to_string(n) + ")");
  axis /= n;
}

namespace {

// A length of a visual: positive and at most 1e3 m.
double visual_length(JsonObject& o, const std::string& key) {
  const double v = o.number(key);
  if (!(v > 0.0 && v <= 1e3)) o.fail(key, "must lie in (0, 1e3] m, got " + std::to_string(v));
  return v;
}

Eigen::Vector3d visual_colour(JsonObject& o, const std::string& key) {
  const auto c = o.numbers(key, 3);
  for (double v : c)
    if (!(v >= 0.0 && v <= 1.0)) o.fail(key, "expected 3 numbers (red, green, blue) in [0, 1]");
  return Eigen::Vector3d(c[0], c[1], c[2]);
}

// "visual": {"shape": "cylinder", "radius": .., "length": .., "origin": {..}, "colour": [r, g, b]}
// (bodies); joints take no origin. Each shape takes only its own sizes.
Visual read_visual(JsonObject o, bool body) {
  Visual v;
  const std::string shape = o.string("shape", "default");
  if (shape == "default") v.shape = VisualShape::Default;
  else if (shape == "cylinder") v.shape = VisualShape::Cylinder;
  else if (shape == "box") v.shape = VisualShape::Box;
  else if (shape == "sphere") v.shape = VisualShape::Sphere;
  else if (shape == "capsule") v.shape = VisualShape::Capsule;
  else o.fail("shape", "unknown shape '" + shape + "' (cylinder, box, sphere, capsule, default)");
  const bool box = v.shape == VisualShape::Box, sphere = v.shape == VisualShape::Sphere;
  if (o.has("radius")) {
    if (box) o.fail("radius", "a box takes \"size\" (3 full extents), not a radius");
    v.radius = visual_length(o, "radius");
  }
  if (o.has("length")) {
    if (box || sphere) o.fail("length", std::string("a ") + shape + " takes no length");
    v.length = visual_length(o, "length");
  }
  if (o.has("size")) {
    if (!box) o.fail("size", "only a box takes \"size\" (3 full extents); a " + shape + " takes radius and length");
    const auto e = o.numbers("size", 3);
    for (double x : e)
      if (!(x > 0.0 && x <= 1e3)) o.fail("size", "expected 3 full extents in (0, 1e3] m");
    v.size = Eigen::Vector3d(e[0], e[1], e[2]);
  }
  if (box && !v.size) o.fail("size", "a box needs \"size\": [x, y, z] (full extents, m)");
  if (body && o.has("origin")) v.origin = read_pose(o.object("origin"), "xyz");
  if (o.has("colour")) v.colour = visual_colour(o, "colour");
  o.finish();
  return v;
}

// "rail": true | false | {"length": .., "centre": .., "radius": .., "colour": [..]}
RailVisual read_rail(JsonObject& joint, const std::string& key) {
  RailVisual r;
  const nlohmann::json& raw = joint.raw(key);
  if (raw.is_boolean()) {
    r.shown = raw.get<bool>();
    return r;
  }
  if (!raw.is_object()) joint.fail(key, "expected true, false or an object {length, centre, radius, colour}");
  JsonObject o = joint.object(key);
  r.shown = true;
  if (o.has("length")) r.length = visual_length(o, "length");
  if (o.has("centre")) {
    r.centre = o.number("centre");
    if (!(std::abs(*r.centre) <= 1e3)) o.fail("centre", "must lie within 1e3 m");
  }
  if (o.has("radius")) r.radius = visual_length(o, "radius");
  if (o.has("colour")) r.colour = visual_colour(o, "colour");
  o.finish();
  return r;
}

BodyDesc read_body(JsonObject o, const ChainDesc* chain) {
  BodyDesc b;
  b.name = o.name("name");
  b.mass = o.number("mass");
  if (!(b.mass > 0.0)) o.fail("mass", "must be positive, got " + std::to_string(b.mass));
  b.com = o.vec3("com");
  b.inertia = read_inertia(o, "inertia");
  if (chain) {
    const std::string link = o.string("link");
    b.link = -1;
    for (size_t j = 0; j < chain->joints.size(); ++j)
      if (chain->joints[j].name == link) b.link = static_cast<int>(j);
    if (b.link < 0) o.fail("link", "no joint named '" + link + "' in chain '" + chain->name + "'");
  }
  if (o.has("visual")) b.visual = read_visual(o.object("visual"), true);
  o.finish();
  return b;
}

JointDesc read_joint(JsonObject o) {
  JointDesc j;
  j.name = o.name("name");
  read_joint_motion(o, j.type, j.origin, j.axis);
  j.actuated = o.boolean("actuated", false);
  j.seed = o.number("seed", 0.0);
  // "range": a limit of the motion (a stroke), checked at assembly and while
  // running; "branch": only selects the assembly branch at the start (an elbow
  // sign), the motion may leave it (a chain through full extension).
  for (const char* key : {"range", "branch"}) {
    if (!o.has(key)) continue;
    if (j.lower > -1e300) o.fail(key, "give either \"range\" or \"branch\", not both");
    const auto r = o.numbers(key, 2);
    if (!(r[0] < r[1])) o.fail(key, "lower bound must be below upper bound");
    j.lower = r[0];
    j.upper = r[1];
    j.limits_motion = std::string(key) == "range";
  }
  if (o.has("visual")) {
    JsonObject vo = o.object("visual");
    if (vo.has("rail")) {
      if (j.type != JointType::Prismatic) vo.fail("rail", "only a prismatic joint has a rail");
      j.rail = read_rail(vo, "rail");
    }
    j.visual = read_visual(vo, false);
  }
  o.finish();
  return j;
}

}  // namespace

MechanismDesc load_mechanism(const std::string& path) {
  const nlohmann::json j = JsonObject::parse_file(path);
  if (is_graph_mechanism(j))
    throw InputError(path + ": a mechanism in the graph format: `loopsim simulate`, `inspect` and `render` run it; "
                     "view and bench take the chain format");
  MechanismDesc m = read_chain_mechanism(j, path);
  validate(m);
  return m;
}

MechanismDesc read_chain_mechanism(const nlohmann::json& j, const std::string& path) {
  JsonObject o(j, path, "");
  MechanismDesc m;
  m.file = path;
  m.name = o.name("name");
  o.string("note", "");
  const std::string task = o.string("task_space");
  if (task == "planar") m.task = TaskSpace::Planar;
  else if (task == "spatial") m.task = TaskSpace::Spatial;
  else o.fail("task_space", "unknown task space '" + task + "' (planar, spatial)");
  m.home = read_pose(o.object("home"), "position");
  m.platform = read_body(o.object("platform"), nullptr);
  for (JsonObject& co : o.objects("chains")) {
    ChainDesc c;
    c.name = co.name("name");
    for (JsonObject& jo : co.objects("joints")) c.joints.push_back(read_joint(jo));
    for (size_t j = 1; j < c.joints.size(); ++j)
      if (c.joints[j].rail.shown.value_or(false))
        co.fail("joints[" + std::to_string(j) + "].visual.rail",
                "a rail is drawn for a prismatic joint fixed to the base (the first joint of its chain) only");
    c.platform_frame = read_pose(co.object("platform_frame"), "xyz");
    for (JsonObject& bo : co.objects("bodies")) c.bodies.push_back(read_body(bo, &c));
    co.finish();
    m.chains.push_back(std::move(c));
  }
  o.finish();
  validate_chains(m);
  return m;
}

std::string fully_parallel_problem(const MechanismDesc& m) {
  const int no = task_dim(m.task);
  const std::string f = m.file + ": ";
  if (static_cast<int>(m.chains.size()) != no)
    return f + "field 'chains': a fully parallel " + std::string(no == 3 ? "planar" : "spatial") + " mechanism needs " +
           std::to_string(no) + " chains, got " + std::to_string(m.chains.size());
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    const std::string where = f + "field 'chains[" + std::to_string(r) + "].joints': ";
    if (static_cast<int>(c.joints.size()) != no)
      return where + "each chain needs N_j = N_o = " + std::to_string(no) + " joints, got " +
             std::to_string(c.joints.size());
    int actuated = 0;
    for (const JointDesc& jd : c.joints) actuated += jd.actuated ? 1 : 0;
    if (actuated != 1) return where + "exactly one actuated joint per chain is required, got " + std::to_string(actuated);
  }
  return "";
}

void validate(const MechanismDesc& m) {
  const std::string problem = fully_parallel_problem(m);
  if (!problem.empty()) throw InputError(problem);
  validate_chains(m);
}

void validate_chains(const MechanismDesc& m) {
  const std::string f = m.file + ": ";
  if (m.chains.empty()) throw InputError(f + "field 'chains': empty");
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const ChainDesc& c = m.chains[r];
    const std::string where = f + "field 'chains[" + std::to_string(r) + "].joints': ";
    if (c.joints.empty()) throw InputError(where + "empty");
    if (m.task == TaskSpace::Planar) {
      // planar: every joint frame must keep z along world z, revolutes about z, prismatics in the plane
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      for (const JointDesc& jd : c.joints) {
        R = R * jd.origin.R;
        const Eigen::Vector3d w = R * jd.axis;
        const bool ok = jd.type == JointType::Revolute ? std::abs(std::abs(w.z()) - 1.0) < 1e-12
                                                       : std::abs(w.z()) < 1e-12;
        if (!ok || std::abs(jd.origin.p.z()) > 1e-12 || std::abs(std::abs(R(2, 2)) - 1.0) > 1e-12)
          throw InputError(where + "joint '" + jd.name + "' leaves the plane (planar mechanisms need revolute axes "
                           "along z, prismatic axes and offsets in the xy plane)");
      }
    }
    if (c.bodies.size() > c.joints.size())
      throw InputError(f + "chain '" + c.name + "' has more bodies than joints");
  }
  // Names identify chains in messages, joints within a chain (a body's "link")
  // and bodies in the trajectory CSV's columns: each must be unique.
  auto unique = [&](std::map<std::string, std::string>& seen, const std::string& name, const std::string& field,
                    const char* what) {
    const auto [it, fresh] = seen.emplace(name, field);
    if (!fresh)
      throw InputError(f + "field '" + field + "': " + what + " name '" + name + "' is already used by '" + it->second + "'");
  };
  std::map<std::string, std::string> chains, bodies{{m.platform.name, "platform.name"}};
  for (size_t r = 0; r < m.chains.size(); ++r) {
    const std::string base = "chains[" + std::to_string(r) + "]";
    unique(chains, m.chains[r].name, base + ".name", "chain");
    std::map<std::string, std::string> joints;
    for (size_t j = 0; j < m.chains[r].joints.size(); ++j)
      unique(joints, m.chains[r].joints[j].name, base + ".joints[" + std::to_string(j) + "].name", "joint");
    for (size_t b = 0; b < m.chains[r].bodies.size(); ++b)
      unique(bodies, m.chains[r].bodies[b].name, base + ".bodies[" + std::to_string(b) + "].name", "body");
  }
}

}  // namespace loopsim
