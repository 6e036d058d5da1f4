#include "sim/io/graph_scene.hpp"

#include <cmath>
#include <filesystem>

#include "sim/io/json_reader.hpp"
#include "sim/model/error.hpp"

namespace loopsim {
namespace {

int joint_index(const GraphMechanism& g, const std::string& name) {
  for (size_t j = 0; j < g.joints.size(); ++j)
    if (g.joints[j].name == name) return static_cast<int>(j);
  return -1;
}

// {"joint name": value, ...}: each name a joint of the mechanism.
std::map<std::string, double> joint_values(JsonObject& o, const std::string& key, const GraphMechanism& g) {
  std::map<std::string, double> out;
  const nlohmann::json& raw = o.raw(key);
  if (!raw.is_object()) o.fail(key, "expected an object {\"joint name\": number, ...}");
  JsonObject values = o.object(key);
  for (const auto& item : raw.items()) {
    if (joint_index(g, item.key()) < 0) values.fail(item.key(), "no joint named '" + item.key() + "'");
    const double v = values.number(item.key());
    if (!(std::abs(v) <= 1e6)) values.fail(item.key(), "must lie within 1e6");
    out[item.key()] = v;
  }
  values.finish();
  return out;
}

void read_actuator(JsonObject o, GraphScene& s) {
  const GraphMechanism& g = s.mechanism.mechanism;
  s.efforts.setZero(g.coordinates());
  const std::string law = o.string("law", "none");
  if (law == "none") {
    o.finish();
    return;
  }
  if (law != "constant")
    o.fail("law", "'" + law + "': a graph mechanism runs \"none\" or \"constant\" (held efforts) for now");
  for (const auto& [name, v] : joint_values(o, "efforts", g)) {
    const int j = joint_index(g, name);
    if (!g.joints[j].actuated) o.fail("efforts", "joint '" + name + "' is not actuated");
    s.efforts[j] = v;
  }
  o.finish();
}

void read_solver(JsonObject o, GraphScene& s) {
  if (o.has("dt")) s.dt = o.positive("dt");
  if (!(s.dt <= 0.1)) o.fail("dt", "must lie in (0, 0.1] s");
  const std::string integrator = o.string("integrator", "rk4");
  if (integrator != "rk4") o.fail("integrator", "'" + integrator + "': a graph mechanism steps with rk4 for now");
  o.finish();
}

}  // namespace

bool is_graph_scene(const std::string& path) {
  try {
    const nlohmann::json j = JsonObject::parse_file(path);
    if (!j.is_object() || !j.contains("mechanism")) return false;
    JsonObject o(j, path, "");
    return is_graph_mechanism(JsonObject::parse_file(referenced_file(o, "mechanism")));
  } catch (const InputError&) {
    return false;
  }
}

GraphScene load_graph_scene(const std::string& path) {
  const nlohmann::json j = JsonObject::parse_file(path);
  JsonObject o(j, path, "");
  GraphScene s;
  s.file = path;
  s.name = scene_name(o);
  s.description = o.string("description", "");
  s.mechanism_file = referenced_file(o, "mechanism");
  s.mechanism = load_graph_file(s.mechanism_file);
  if (o.has("gravity")) s.gravity = o.vec3("gravity");
  if (!(s.gravity.norm() <= 1e3)) o.fail("gravity", "must be at most 1e3 m/s^2");
  if (o.has("duration")) s.duration = o.positive("duration");
  if (!(s.duration <= 1e6)) o.fail("duration", "must lie in (0, 1e6] s");
  if (o.has("initial")) {
    JsonObject init = o.object("initial");
    if (init.has("rates")) s.initial_rates = joint_values(init, "rates", s.mechanism.mechanism);
    init.finish();
  }
  if (o.has("actuator")) read_actuator(o.object("actuator"), s);
  else s.efforts.setZero(s.mechanism.mechanism.coordinates());
  if (o.has("solver")) read_solver(o.object("solver"), s);
  if (!(s.duration / s.dt <= 1e9)) o.fail("duration", "gives more than 1e9 steps of dt");
  o.finish();
  return s;
}

}  // namespace loopsim
