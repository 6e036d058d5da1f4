#include "sim/io/scene_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim/model/error.hpp"
#include "sim/io/json_reader.hpp"
#include "sim/io/mechanism_io.hpp"
#include "sim/io/torque_csv.hpp"

namespace loopsim {

namespace {

ActuatorLaw read_actuator(JsonObject o, int n, const std::string& scene_dir, bool& offset_is_home) {
  ActuatorLaw a;
  const std::string law = o.string("law");
  a.period = o.has("period") ? o.positive("period") : 1e-3;
  if (a.period > kMaxDuration) o.fail("period", "must be at most 1e6 s");
  offset_is_home = true;
  if (law == "none") {
    a.kind = ActuatorLaw::Kind::None;
  } else if (law == "pd") {
    a.kind = ActuatorLaw::Kind::Pd;
    a.kp = o.number("kp");
    a.kd = o.number("kd");
    if (a.kp < 0) o.fail("kp", "must not be negative");
    if (a.kd < 0) o.fail("kd", "must not be negative");
    JsonObject ref = o.object("reference");
    a.amplitude = ref.numbers("amplitude", n);
    a.frequency = ref.number("frequency");
    a.phase = ref.has("phase") ? ref.numbers("phase", n) : std::vector<double>(n, 0.0);
    if (ref.has("offset")) {
      if (ref.raw("offset").is_string()) {
        if (ref.string("offset") != "home") ref.fail("offset", "expected \"home\" or " + std::to_string(n) + " numbers");
      } else {
        a.offset = ref.numbers("offset", n);
        offset_is_home = false;
      }
    }
    ref.finish();
  } else if (law == "constant") {
    a.kind = ActuatorLaw::Kind::Constant;
    a.constant = o.numbers("effort", n);
  } else if (law == "csv") {
    a.kind = ActuatorLaw::Kind::Csv;
    std::filesystem::path p = o.string("file");
    if (p.is_relative()) p = std::filesystem::path(scene_dir) / p;
    a.csv_file = p.string();
    try {
      load_torque_csv(a, a.csv_file, n);
    } catch (const InputError& e) {
      o.fail("file", e.what());  // names the scene's field and then the file's line
    }
  } else {
    o.fail("law", "unknown actuator law '" + law + "' (none, pd, constant, csv)");
  }
  o.finish();
  return a;
}

SolverSettings read_solver(JsonObject o) {
  SolverSettings s;
  if (o.has("method") && !parse_method(o.string("method"), s.method))
    o.fail("method", "unknown method '" + o.string("method") + "' (" + name_list(kMethods) + ")");
  if (o.has("integrator") && !parse_integrator(o.string("integrator"), s.integrator))
    o.fail("integrator", "unknown integrator '" + o.string("integrator") + "' (" + name_list(kIntegrators) + ")");
  if (o.has("dt")) s.dt = o.positive("dt");
  s.projection = o.boolean("projection", s.projection);
  if (o.has("independent_joints")) {
    const std::string v = o.string("independent_joints");
    if (v != "adaptive" && v != "actuated") o.fail("independent_joints", "expected \"adaptive\" or \"actuated\", got '" + v + "'");
    s.adaptive_partition = v == "adaptive";
  }
  if (o.has("ictm_rcond_min")) s.ictm_rcond_min = o.positive("ictm_rcond_min");
  if (o.has("singular_rcond_min")) s.singular_rcond_min = o.positive("singular_rcond_min");
  if (!(s.ictm_rcond_min <= 1.0)) o.fail("ictm_rcond_min", "a reciprocal condition number: at most 1");
  if (!(s.singular_rcond_min <= 1.0)) o.fail("singular_rcond_min", "a reciprocal condition number: at most 1");
  if (o.has("partition_search")) s.partition_search = o.number("partition_search");
  if (o.has("partition_return")) s.partition_return = o.number("partition_return");
  if (!(s.partition_return >= 1.0 && s.partition_search > s.partition_return && s.partition_search <= 1e6))
    o.fail("partition_search", "need 1 <= partition_return < partition_search <= 1e6");
  if (o.has("tol")) {
    s.tol = o.positive("tol");
    if (!(s.tol >= 1e-14 && s.tol <= 1.0)) o.fail("tol", "must be in [1e-14, 1]");
  }
  if (o.has("on_defect") && !parse_policy(o.string("on_defect"), s.on_defect))
    o.fail("on_defect", "expected \"stop\", \"warn\" or \"ignore\", got '" + o.string("on_defect") + "'");
  if (o.has("defect_max")) s.defect_max = o.positive("defect_max");
  if (o.has("balance_max")) s.balance_max = o.positive("balance_max");
  o.finish();
  return s;
}

}  // namespace

Scene load_scene(const std::string& path) {
  const nlohmann::json j = JsonObject::parse_file(path);
  JsonObject o(j, path, "");
  Scene s;
  s.file = path;
  s.name = scene_name(o);
  s.description = o.string("description", "");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  s.mechanism = load_mechanism(referenced_file(o, "mechanism"));
  const int n = task_dim(s.mechanism.task);
  s.gravity = o.vec3("gravity");
  s.duration = o.positive("duration");
  if (s.duration > kMaxDuration) o.fail("duration", "must be at most 1e6 s");
  if (o.has("initial")) {
    JsonObject in = o.object("initial");
    if (in.has("pose")) {
      if (in.raw("pose").is_string()) {
        if (in.string("pose") != "home") in.fail("pose", "expected \"home\" or an object {position, rpy|R}");
      } else {
        JsonObject po = in.object("pose");
        s.initial.home = false;
        s.initial.pose.p = po.vec3("position");
        s.initial.pose.R = read_rotation(po);
        po.finish();
      }
    }
    if (in.has("actuated_positions")) s.initial.actuated_positions = in.numbers("actuated_positions", n);
    if (in.has("actuated_velocities")) s.initial.actuated_velocities = in.numbers("actuated_velocities", n);
    in.finish();
  }
  if (s.initial.actuated_velocities.empty()) s.initial.actuated_velocities.assign(n, 0.0);
  s.actuator = read_actuator(o.object("actuator"), n, dir, s.offset_is_home);
  if (o.has("solver")) s.solver = read_solver(o.object("solver"));
  if (o.has("limits") && !parse_policy(o.string("limits"), s.limits))
    o.fail("limits", "expected \"stop\", \"warn\" or \"ignore\", got '" + o.string("limits") + "'");
  if (o.has("ode")) s.ode = read_ode_settings(o.object("ode"));
  if (o.has("render")) s.render = read_render_settings(o.object("render"));
  o.finish();
  check_step(s, path + ": field 'solver.dt'");
  return s;
}

}  // namespace loopsim
