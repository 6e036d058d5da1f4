#include "sim/io/graph_scene.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "sim/io/json_reader.hpp"
#include "sim/model/error.hpp"
#include "sim/model/graph_from_chains.hpp"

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

// values[j] = v for each {"joint": v} (actuated joints only).
void actuated_values(JsonObject& o, const std::string& key, const GraphMechanism& g, Eigen::VectorXd& values) {
  for (const auto& [name, v] : joint_values(o, key, g)) {
    const int j = joint_index(g, name);
    if (!g.joints[j].actuated) o.fail(key, "joint '" + name + "' is not actuated");
    values[j] = v;
  }
}

// "limits": {"joint": [min, max]} for every actuated joint, min < max.
void read_limits(JsonObject& o, const GraphMechanism& g, GraphLaw& law) {
  const nlohmann::json& raw = o.raw("limits");
  if (!raw.is_object()) o.fail("limits", "expected an object {\"actuated joint\": [min, max], ...}");
  JsonObject limits = o.object("limits");
  const int n = g.coordinates();
  law.limit_min.setConstant(n, -1.0);
  law.limit_max.setConstant(n, 1.0);
  std::vector<bool> given(n, false);
  for (const auto& item : raw.items()) {
    const int j = joint_index(g, item.key());
    if (j < 0) limits.fail(item.key(), "no joint named '" + item.key() + "'");
    if (!g.joints[j].actuated) limits.fail(item.key(), "joint '" + item.key() + "' is not actuated");
    const std::vector<double> mm = limits.numbers(item.key(), 2);
    if (!(mm[0] < mm[1]) || !(std::abs(mm[0]) <= 1e9 && std::abs(mm[1]) <= 1e9))
      limits.fail(item.key(), "expected [min, max] with min < max, within 1e9");
    law.limit_min[j] = mm[0];
    law.limit_max[j] = mm[1];
    given[j] = true;
  }
  limits.finish();
  for (int j = 0; j < n; ++j)
    if (g.joints[j].actuated && !given[j]) o.fail("limits", "no limits for actuated joint '" + g.joints[j].name + "'");
}

void read_actuator(JsonObject o, GraphScene& s) {
  const GraphMechanism& g = s.mechanism.mechanism;
  const int n = g.coordinates();
  GraphLaw& law = s.law;
  s.efforts.setZero(n);
  law.effort.setZero(n);
  const std::string kind = o.string("law", "none");
  if (kind == "none") {
    law.kind = GraphLaw::Kind::None;
  } else if (kind == "constant") {
    law.kind = GraphLaw::Kind::Constant;
    actuated_values(o, "efforts", g, law.effort);
    s.efforts = law.effort;
  } else if (kind == "pd") {
    law.kind = GraphLaw::Kind::Pd;
    law.kp = o.number("kp");
    law.kd = o.number("kd");
    if (!(law.kp >= 0 && law.kp <= 1e9)) o.fail("kp", "must lie in [0, 1e9]");
    if (!(law.kd >= 0 && law.kd <= 1e9)) o.fail("kd", "must lie in [0, 1e9]");
    law.amplitude.setZero(n);
    law.phase.setZero(n);
    if (o.has("reference")) {
      JsonObject ref = o.object("reference");
      if (ref.has("amplitude")) actuated_values(ref, "amplitude", g, law.amplitude);
      if (ref.has("phase")) actuated_values(ref, "phase", g, law.phase);
      law.frequency = ref.number("frequency", 0.0);
      if (!(law.frequency >= 0 && law.frequency <= 1e6)) ref.fail("frequency", "must lie in [0, 1e6] Hz");
      if (ref.has("offset")) {
        if (ref.raw("offset").is_string()) {
          if (ref.string("offset") != "home") ref.fail("offset", "expected \"home\" or {\"joint\": value, ...}");
        } else {
          law.offset.setConstant(n, std::numeric_limits<double>::quiet_NaN());  // not named: the assembled home
          actuated_values(ref, "offset", g, law.offset);
        }
      }
      ref.finish();
    }
  } else {
    o.fail("law", "'" + kind + "': a graph mechanism runs \"none\", \"constant\" or \"pd\"");
  }
  if (o.has("limits")) read_limits(o, g, law);
  if (o.has("weights")) {
    law.weight.setZero(n);  // 0: not given
    for (const auto& [name, v] : joint_values(o, "weights", g)) {
      const int j = joint_index(g, name);
      if (!g.joints[j].actuated) o.fail("weights", "joint '" + name + "' is not actuated");
      if (!(v > 0.0)) o.fail("weights", "joint '" + name + "': must be positive");
      law.weight[j] = v;
    }
  }
  o.finish();
}

void read_solver(JsonObject o, GraphScene& s) {
  if (o.has("dt")) s.dt = o.positive("dt");
  if (!(s.dt <= 0.1)) o.fail("dt", "must lie in (0, 0.1] s");
  s.integrator = o.string("integrator", "rk4");
  if (s.integrator != "rk4" && s.integrator != "rk45")
    o.fail("integrator", "'" + s.integrator + "': a graph mechanism steps with rk4 or rk45");
  if (o.has("tol")) s.tol = o.positive("tol");
  if (!(s.tol >= 1e-15 && s.tol <= 1.0)) o.fail("tol", "must lie in [1e-15, 1]");
  const std::string independent = o.string("independent_joints", "adaptive");
  if (independent != "adaptive" && independent != "actuated")
    o.fail("independent_joints", "expected \"adaptive\" or \"actuated\", got '" + independent + "'");
  s.adaptive_partition = independent == "adaptive";
  o.finish();
}

}  // namespace

bool is_graph_scene(const std::string& path) {
  try {
    const nlohmann::json j = JsonObject::parse_file(path);
    if (!j.is_object() || !j.contains("mechanism")) return false;
    JsonObject o(j, path, "");
    const std::string mechanism = referenced_file(o, "mechanism");
    return runs_on_general_path(JsonObject::parse_file(mechanism), mechanism);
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
  if (o.has("actuator")) {
    read_actuator(o.object("actuator"), s);
  } else {
    s.efforts.setZero(s.mechanism.mechanism.coordinates());
    s.law.effort = s.efforts;
  }
  if (o.has("solver")) read_solver(o.object("solver"), s);
  const std::string limits = o.string("limits", "stop");
  if (!parse_policy(limits, s.limits))
    o.fail("limits", "'" + limits + "': expected one of " + name_list(kPolicies));
  if (!(s.duration / s.dt <= 1e9)) o.fail("duration", "gives more than 1e9 steps of dt");
  o.finish();
  return s;
}

GraphScene graph_scene_from_chain_scene(const Scene& s) {
  auto refuse = [&](const std::string& field, const std::string& why) {
    throw InputError(s.file + ": field '" + field + "': " + why + " (--path general)");
  };
  GraphScene g;
  g.file = s.file;
  g.name = s.name;
  g.description = s.description;
  g.mechanism_file = s.mechanism.file;
  g.mechanism = graph_file_from_chains(s.mechanism);
  g.gravity = s.gravity;
  g.duration = s.duration;
  g.dt = s.solver.dt;
  g.limits = s.limits;
  g.adaptive_partition = s.solver.adaptive_partition;
  if (s.solver.integrator != Integrator::Rk4 && s.solver.integrator != Integrator::Rk45)
    refuse("solver.integrator", std::string("'") + integrator_name(s.solver.integrator) +
                                    "': the general path steps with rk4 or rk45");
  g.integrator = integrator_name(s.solver.integrator);
  g.tol = s.solver.tol;
  if (!s.initial.home || !s.initial.actuated_positions.empty())
    refuse("initial", "the general path starts at the home pose");
  const GraphMechanism& m = g.mechanism.mechanism;
  const ChainGraphIndex ix = chain_graph_index(s.mechanism);
  std::vector<int> actuated;  // tree joint of actuator i, in the chain law's order
  for (size_t r = 0; r < s.mechanism.chains.size(); ++r)
    for (size_t j = 0; j < s.mechanism.chains[r].joints.size(); ++j)
      if (s.mechanism.chains[r].joints[j].actuated) actuated.push_back(ix.chain_joint(static_cast<int>(r), static_cast<int>(j)));
  for (size_t i = 0; i < s.initial.actuated_velocities.size() && i < actuated.size(); ++i)
    g.initial_rates[m.joints[actuated[i]].name] = s.initial.actuated_velocities[i];
  const int n = m.coordinates();
  const ActuatorLaw& a = s.actuator;
  GraphLaw& law = g.law;
  law.effort.setZero(n);
  g.efforts.setZero(n);
  if (a.kind == ActuatorLaw::Kind::Csv) refuse("actuator.law", "a torque history is not taken by the general path");
  if (a.kind != ActuatorLaw::Kind::None && std::abs(a.period - s.solver.dt) > 1e-12 * a.period)
    refuse("actuator.period", "the general path evaluates the law every step: the period must equal solver.dt");
  law.kind = a.kind == ActuatorLaw::Kind::Pd         ? GraphLaw::Kind::Pd
             : a.kind == ActuatorLaw::Kind::Constant ? GraphLaw::Kind::Constant
                                                     : GraphLaw::Kind::None;
  law.kp = a.kp;
  law.kd = a.kd;
  law.frequency = a.frequency;
  law.amplitude.setZero(n);
  law.phase.setZero(n);
  law.offset.setConstant(n, std::numeric_limits<double>::quiet_NaN());  // NaN: the assembled home
  for (size_t i = 0; i < actuated.size(); ++i) {
    const int j = actuated[i];
    if (i < a.amplitude.size()) law.amplitude[j] = a.amplitude[i];
    if (i < a.phase.size()) law.phase[j] = a.phase[i];
    if (!s.offset_is_home && i < a.offset.size()) law.offset[j] = a.offset[i];
    if (i < a.constant.size()) law.effort[j] = a.constant[i];
  }
  g.efforts = law.effort;
  return g;
}

}  // namespace loopsim
