#include "app/view/view_script.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include "app/view/viewer.hpp"
#include "sim/error.hpp"
#include "sim/json_reader.hpp"

namespace loopsim::view {
namespace {

using nlohmann::json;

const char* kFields =
    "law kp kd frequency offset[i] amplitude[i] phase[i] effort[i] method integrator dt projection independent "
    "gravity[i] ode ode.stepper ode.erp ode.cfm ode.dt speed plot_window follow panel camera.azimuth "
    "camera.elevation camera.distance";

int parse_button(JsonObject& o, const std::string& key) {
  const std::string b = o.string(key, "left");
  if (b == "left") return 0;
  if (b == "right") return 1;
  if (b == "middle") return 2;
  o.fail(key, "expected left, right or middle, got '" + b + "'");
}

// "name[i]" -> ("name", i); plain names give i = -1
std::pair<std::string, int> indexed(const std::string& name) {
  static const std::regex re(R"(([a-z_.]+)\[(\d{1,3})\])");
  std::smatch m;
  if (std::regex_match(name, m, re)) return {m[1].str(), std::stoi(m[2].str())};
  return {name, -1};
}

double number(const json& v, const std::string& where) {
  if (!v.is_number()) throw InputError(where + ": expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(where + ": expected a finite number");
  return x;
}

bool boolean(const json& v, const std::string& where) {
  if (!v.is_boolean()) throw InputError(where + ": expected true or false, got " + v.dump());
  return v.get<bool>();
}

std::string text(const json& v, const std::string& where) {
  if (!v.is_string()) throw InputError(where + ": expected a string, got " + v.dump());
  return v.get<std::string>();
}

}  // namespace

int key_code(const std::string& k) {
  if (k == "space") return GLFW_KEY_SPACE;
  if (k == "right") return GLFW_KEY_RIGHT;
  if (k == "backspace") return GLFW_KEY_BACKSPACE;
  if (k == "[") return GLFW_KEY_LEFT_BRACKET;
  if (k == "]") return GLFW_KEY_RIGHT_BRACKET;
  if (k == "tab") return GLFW_KEY_TAB;
  if (k.size() == 1 && k[0] >= 'a' && k[0] <= 'z') return GLFW_KEY_A + (k[0] - 'a');
  return -1;
}

Script::Script(const std::string& path) {
  const json root = JsonObject::parse_file(path);
  JsonObject o(root, path, "");
  const std::string clock = o.string("clock", "wall");
  if (clock != "wall" && clock != "frames") o.fail("clock", "expected \"wall\" or \"frames\", got '" + clock + "'");
  frame_clock_ = clock == "frames";
  fps_ = o.has("fps") ? o.positive("fps") : 60.0;
  if (fps_ > 1000) o.fail("fps", "must be at most 1000");
  std::vector<JsonObject> list = o.objects("actions");
  double last = 0;
  for (size_t k = 0; k < list.size(); ++k) {
    JsonObject& a = list[k];
    ScriptAction s;
    s.where = path + ": actions[" + std::to_string(k) + "]";
    s.at = a.number("at");
    if (s.at < 0 || s.at > 1e6) a.fail("at", "must lie in [0, 1e6] s");
    if (s.at < last) a.fail("at", "actions must be in time order");
    last = s.at;
    s.ctrl = a.boolean("ctrl", false);
    if (a.has("set")) {
      s.what = "set";
      s.name = a.string("set");
      s.value = a.raw("value");
      const std::string base = indexed(s.name).first;
      if (std::string(" ") .append(kFields).append(" ").find(" " + (indexed(s.name).second >= 0 ? base + "[i]" : base) + " ") ==
          std::string::npos)
        a.fail("set", "unknown field '" + s.name + "' (" + kFields + ")");
    } else if (a.has("key")) {
      s.what = "key";
      s.name = a.string("key");
      if (key_code(s.name) < 0) a.fail("key", "unknown key '" + s.name + "' (space right backspace [ ] tab a..z)");
    } else if (a.has("mouse")) {
      s.what = "mouse";
      s.name = a.string("mouse");
      if (s.name != "press" && s.name != "move" && s.name != "release")
        a.fail("mouse", "expected press, move or release, got '" + s.name + "'");
      s.x = a.number("x");
      s.y = a.number("y");
      s.button = parse_button(a, "button");
    } else if (a.has("drag")) {
      JsonObject d = a.object("drag");
      // from/to in window pixels, or from_world (a point of the scene, where it
      // shows at the press) and by (pixels)
      std::vector<double> from{0, 0}, to;
      if (d.has("from_world")) {
        const Eigen::Vector3d w = d.vec3("from_world");
        s.world = true;
        for (int i = 0; i < 3; ++i) s.w[i] = w[i];
        to = d.numbers("by", 2);
      } else {
        from = d.numbers("from", 2);
        to = d.numbers("to", 2);
      }
      const double duration = d.has("duration") ? d.positive("duration") : 0.5;
      s.button = parse_button(d, "button");
      s.ctrl = d.boolean("ctrl", s.ctrl);
      d.finish();
      a.finish();
      // press, one move per 1/fps, release: the same events a hand makes
      const int n = std::max(2, static_cast<int>(std::ceil(duration * fps_)));
      for (int i = 0; i <= n; ++i) {
        ScriptAction m = s;
        m.what = "mouse";
        m.name = i == 0 ? "press" : "move";
        m.at = s.at + duration * i / n;
        m.x = from[0] + (to[0] - from[0]) * i / n;
        m.y = from[1] + (to[1] - from[1]) * i / n;
        actions_.push_back(m);
      }
      ScriptAction r = actions_.back();
      r.name = "release";
      actions_.push_back(r);
      continue;  // later actions may fall inside the drag: sorted below
    } else if (a.has("scroll")) {
      s.what = "scroll";
      s.y = a.number("scroll");
    } else if (a.has("resize")) {
      s.what = "resize";
      const std::vector<double> wh = a.numbers("resize", 2);
      if (!(wh[0] >= 16 && wh[0] <= 8192 && wh[1] >= 16 && wh[1] <= 8192)) a.fail("resize", "expected [W, H] within 16..8192");
      s.x = wh[0];
      s.y = wh[1];
    } else if (a.has("restart")) {
      s.what = "restart";
      a.boolean("restart", true);
    } else if (a.has("quit")) {
      s.what = "quit";
      a.boolean("quit", true);
    } else {
      for (const char* f : {"screenshot", "save", "dump", "record"})
        if (a.has(f)) {
          s.what = f;
          s.name = a.string(f);
          if (s.name.empty()) a.fail(f, "expected a file name");
        }
      if (s.what.empty())
        a.fail("at", "an action needs one of set, key, mouse, drag, scroll, resize, restart, screenshot, save, dump, record, quit");
    }
    a.finish();
    actions_.push_back(s);
  }
  o.finish();
  std::stable_sort(actions_.begin(), actions_.end(),
                   [](const ScriptAction& x, const ScriptAction& y) { return x.at < y.at; });
}

void Script::play(Viewer& v, double now) {
  while (next_ < actions_.size() && actions_[next_].at <= now + 1e-9) apply(v, actions_[next_++]);
}

void Script::apply(Viewer& v, const ScriptAction& a) {
  const int mods = a.ctrl ? GLFW_MOD_CONTROL : 0;
  const std::string file = a.name.empty() || a.name[0] == '/' ? a.name : v.opt_.out_dir + "/" + a.name;
  if (a.what == "set") set_field(v, a.name, a.value, a.where);
  else if (a.what == "key") v.key(key_code(a.name), mods);
  else if (a.what == "mouse") {
    Eigen::Vector2d p(a.x, a.y);
    if (a.world) p += v.project(Eigen::Vector3d(a.w[0], a.w[1], a.w[2]));
    v.cursor(p.x(), p.y());
    if (a.name != "move") v.mouse_button(a.button, a.name == "press", mods);
  } else if (a.what == "scroll") v.scroll(a.y);
  else if (a.what == "restart") v.restart();
  else if (a.what == "resize") v.resize(static_cast<int>(a.x), static_cast<int>(a.y));
  else if (a.what == "quit") v.quit();
  else if (a.what == "screenshot") v.screenshot(file);
  else if (a.what == "save") v.save_scene(file);
  else if (a.what == "dump") v.write_state(file);
  else if (a.what == "record") v.toggle_record(file);
}

void set_field(Viewer& v, const std::string& name, const json& value, const std::string& where) {
  const auto [base, i] = indexed(name);
  const std::string w = where + ": field '" + name + "'";
  Scene& s = v.tuned;
  ActuatorLaw& law = s.actuator;
  const int n = v.sim().dof();
  auto slot = [&](std::vector<double>& vec) -> double& {
    if (i < 0 || i >= n) throw InputError(w + ": index must lie in 0.." + std::to_string(n - 1));
    if (static_cast<int>(vec.size()) != n) vec.assign(n, 0.0);
    return vec[i];
  };
  bool law_field = true;
  if (base == "law") {
    const std::string k = text(value, w);
    if (k == "pd") law.kind = ActuatorLaw::Kind::Pd;
    else if (k == "constant" || k == "manual") law.kind = ActuatorLaw::Kind::Constant;
    else if (k == "none") law.kind = ActuatorLaw::Kind::None;
    else if (k == "csv" && !law.csv_t.empty()) law.kind = ActuatorLaw::Kind::Csv;
    else throw InputError(w + ": unknown law '" + k + "' (pd, constant, none; csv if the scene has one)");
    if (law.kind == ActuatorLaw::Kind::Constant && static_cast<int>(law.constant.size()) != n) law.constant.assign(n, 0.0);
  } else if (base == "kp" || base == "kd") {
    const double x = number(value, w);
    if (x < 0) throw InputError(w + ": must not be negative");
    (base == "kp" ? law.kp : law.kd) = x;
  } else if (base == "frequency") {
    law.frequency = number(value, w);
  } else if (base == "offset") {
    slot(law.offset) = number(value, w);
    s.offset_is_home = false;
  } else if (base == "amplitude") {
    slot(law.amplitude) = number(value, w);
  } else if (base == "phase") {
    slot(law.phase) = number(value, w);
  } else if (base == "effort") {
    slot(law.constant) = number(value, w);
  } else {
    law_field = false;
    if (base == "method") {
      if (!parse_method(text(value, w), s.solver.method)) throw InputError(w + ": unknown method (ictm, hocm, pcdm)");
    } else if (base == "integrator") {
      if (!parse_integrator(text(value, w), s.solver.integrator)) throw InputError(w + ": unknown integrator");
    } else if (base == "dt") {
      const double dt = number(value, w);
      if (!(dt > 0 && dt <= 0.1)) throw InputError(w + ": must lie in (0, 0.1] s");
      s.solver.dt = dt;
    } else if (base == "projection") {
      s.solver.projection = boolean(value, w);
    } else if (base == "independent") {
      const std::string k = text(value, w);
      if (k != "adaptive" && k != "actuated") throw InputError(w + ": expected adaptive or actuated");
      s.solver.adaptive_partition = k == "adaptive";
    } else if (base == "gravity") {
      if (i < 0 || i > 2) throw InputError(w + ": index must lie in 0..2");
      s.gravity[i] = number(value, w);
    } else if (base == "ode") {
      v.ode_on = boolean(value, w);
    } else if (base == "ode.stepper") {
      if (!parse_ode_stepper(text(value, w), s.ode.stepper)) throw InputError(w + ": expected world or quick");
    } else if (base == "ode.erp") {
      const double x = number(value, w);
      if (!(x >= 0 && x <= 1)) throw InputError(w + ": must lie in [0, 1]");
      s.ode.erp = x;
    } else if (base == "ode.cfm") {
      const double x = number(value, w);
      if (!(x >= 0 && x <= 1)) throw InputError(w + ": must lie in [0, 1]");
      s.ode.cfm = x;
    } else if (base == "ode.dt") {
      const double x = number(value, w);
      if (!(x >= 0 && x <= 0.1)) throw InputError(w + ": must lie in [0, 0.1] s (0: the minimal model's dt)");
      s.ode.dt = x;
    } else if (base == "speed") {
      v.set_speed(number(value, w));
    } else if (base == "plot_window") {
      const double x = number(value, w);
      if (!(x >= 0.1 && x <= 60)) throw InputError(w + ": must lie in [0.1, 60] s");
      v.plot_window = x;
    } else if (base == "follow") {
      v.follow = boolean(value, w);
    } else if (base == "panel") {
      v.show_panel = boolean(value, w);
    } else if (base == "camera.azimuth") {
      v.camera().azimuth_deg = number(value, w);
    } else if (base == "camera.elevation") {
      v.camera().elevation_deg = std::clamp(number(value, w), -89.0, 89.0);
    } else if (base == "camera.distance") {
      const double d = number(value, w);
      if (!(d > 0)) throw InputError(w + ": must be positive");
      v.camera().distance = d;
    }
  }
  if (law_field) v.law_changed();
}

}  // namespace loopsim::view
