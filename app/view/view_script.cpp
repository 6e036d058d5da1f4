// Reading and checking a viewer script (view_script.hpp); no window needed.
#include "app/view/view_script.hpp"

#include <algorithm>
#include <cmath>

#include "sim/model/error.hpp"
#include "sim/io/json_reader.hpp"
#include "sim/model/render_settings.hpp"
#include "sim/model/scene.hpp"

namespace loopsim::view {
namespace {

using nlohmann::json;

const char* kFields =
    "law kp kd frequency offset[i] amplitude[i] phase[i] effort[i] method integrator dt projection independent "
    "gravity[i] ode ode.stepper ode.erp ode.cfm ode.dt speed plot_window follow panel camera.azimuth "
    "camera.elevation camera.distance";

const char* kKinds[] = {"set", "key", "mouse", "drag", "scroll", "resize", "restart",
                        "quit", "screenshot", "save", "dump", "record"};

// "name[i]" -> ("name", i) for i of 1 to 3 digits; other names give i = -1
std::pair<std::string, int> indexed(const std::string& name) {
  const size_t open = name.find('[');
  if (open == std::string::npos || open == 0 || name.back() != ']') return {name, -1};
  const std::string digits = name.substr(open + 1, name.size() - open - 2);
  if (digits.empty() || digits.size() > 3 || digits.find_first_not_of("0123456789") != std::string::npos) return {name, -1};
  return {name.substr(0, open), std::stoi(digits)};
}

bool known_field(const std::string& name) {
  const auto [base, i] = indexed(name);
  const std::string key = " " + (i >= 0 ? base + "[i]" : base) + " ";
  return (std::string(" ") + kFields + " ").find(key) != std::string::npos;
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

void check_range(double x, double lo, double hi, const std::string& where, const std::string& range) {
  if (!(x >= lo && x <= hi)) throw InputError(where + ": must lie in " + range);
}

int parse_button(JsonObject& o, const std::string& key) {
  const std::string b = o.string(key, "left");
  if (b == "left") return 0;
  if (b == "right") return 1;
  if (b == "middle") return 2;
  o.fail(key, "expected left, right or middle, got '" + b + "'");
}

double pixel(JsonObject& o, const std::string& key) {
  const double x = o.number(key);
  if (!(std::abs(x) <= kMaxPixels)) o.fail(key, "must lie in -1e5..1e5 pixels");
  return x;
}

std::pair<double, double> pixels(JsonObject& o, const std::string& key) {
  const std::vector<double> p = o.numbers(key, 2);
  if (!(std::abs(p[0]) <= kMaxPixels && std::abs(p[1]) <= kMaxPixels)) o.fail(key, "must lie in -1e5..1e5 pixels");
  return {p[0], p[1]};
}

// press, one move per 1/fps, release: the same events a hand makes
void read_drag(JsonObject d, ScriptAction& s, double fps) {
  if (d.has("from_world")) {  // a point of the scene (where it shows at the press) and an offset in pixels
    const Eigen::Vector3d w = d.vec3("from_world");
    if (const char* why = camera_target_problem(w)) d.fail("from_world", why);
    s.world = true;
    for (int i = 0; i < 3; ++i) s.w[i] = w[i];
    std::tie(s.to_x, s.to_y) = pixels(d, "by");
  } else {
    std::tie(s.x, s.y) = pixels(d, "from");
    std::tie(s.to_x, s.to_y) = pixels(d, "to");
  }
  s.duration = d.has("duration") ? d.positive("duration") : 0.5;
  if (s.duration > kMaxDragSeconds) d.fail("duration", "must lie in (0, 60] s");
  s.moves = std::max(2, static_cast<int>(std::ceil(s.duration * fps)));
  s.button = parse_button(d, "button");
  s.ctrl = d.boolean("ctrl", s.ctrl);
  d.finish();
}

std::string file_name(JsonObject& a, const std::string& key) {
  const std::string f = a.string(key);
  if (f.empty()) a.fail(key, "expected a file name");
  if (f.find('\0') != std::string::npos) a.fail(key, "file name contains a NUL character");
  if (f.size() > kMaxPathBytes) a.fail(key, "file name longer than 4096 bytes");
  return f;
}

ScriptAction read_action(JsonObject& a, const ScriptScene& scene, double fps) {
  ScriptAction s;
  s.at = a.number("at");
  if (!(s.at >= 0 && s.at <= kMaxScriptTime)) a.fail("at", "must lie in [0, 1e6] s");
  s.ctrl = a.boolean("ctrl", false);
  for (const char* k : kKinds) {
    if (!a.has(k)) continue;
    if (!s.what.empty()) a.fail(k, "one action per entry (this one also has '" + s.what + "')");
    s.what = k;
  }
  const std::string& what = s.what;
  if (what.empty())
    a.fail("at", "an action needs one of set, key, mouse, drag, scroll, resize, restart, screenshot, save, dump, record, quit");
  if (what == "set") {
    s.name = a.string("set");
    if (!known_field(s.name)) a.fail("set", "unknown field '" + s.name + "' (" + kFields + ")");
    s.field = check_field(s.name, a.raw("value"), scene, a.where("value") + " (set '" + s.name + "')");
  } else if (what == "key") {
    s.name = a.string("key");
    if (!known_key(s.name)) a.fail("key", "unknown key '" + s.name + "' (space right backspace [ ] tab a..z)");
  } else if (what == "mouse") {
    s.name = a.string("mouse");
    if (s.name != "press" && s.name != "move" && s.name != "release")
      a.fail("mouse", "expected press, move or release, got '" + s.name + "'");
    s.x = pixel(a, "x");
    s.y = pixel(a, "y");
    s.button = parse_button(a, "button");
  } else if (what == "drag") {
    read_drag(a.object("drag"), s, fps);
  } else if (what == "scroll") {
    s.y = a.number("scroll");
    if (!(std::abs(s.y) <= kMaxScroll)) a.fail("scroll", "must lie in -100..100 wheel steps");
  } else if (what == "resize") {
    const std::vector<double> wh = a.numbers("resize", 2);
    if (!(wh[0] >= 16 && wh[0] <= 8192 && wh[1] >= 16 && wh[1] <= 8192)) a.fail("resize", "expected [W, H] within 16..8192");
    s.x = std::round(wh[0]);
    s.y = std::round(wh[1]);
  } else if (what == "restart" || what == "quit") {
    if (!a.boolean(what, false)) a.fail(what, "expected true (an action that does nothing is refused)");
  } else {
    s.name = file_name(a, what);
  }
  a.finish();
  return s;
}

}  // namespace

bool known_key(const std::string& k) {
  if (k == "space" || k == "right" || k == "backspace" || k == "[" || k == "]" || k == "tab") return true;
  return k.size() == 1 && k[0] >= 'a' && k[0] <= 'z';
}

Script::Script(const std::string& path, const ScriptScene& scene) {
  const json root = JsonObject::parse_file(path);
  JsonObject o(root, path, "");
  const std::string clock = o.string("clock", "wall");
  if (clock != "wall" && clock != "frames") o.fail("clock", "expected \"wall\" or \"frames\", got '" + clock + "'");
  frame_clock_ = clock == "frames";
  fps_ = o.number("fps", 60.0);
  if (!(fps_ >= kMinScriptFps && fps_ <= kMaxScriptFps)) o.fail("fps", "must lie in 1..1000 frames per second");
  if (o.has("actions") && o.raw("actions").is_array() && o.raw("actions").size() > kMaxActions)
    o.fail("actions", "more than 100000 actions");
  std::vector<JsonObject> list = o.objects("actions");
  double last = 0;
  for (size_t k = 0; k < list.size(); ++k) {
    JsonObject& a = list[k];
    ScriptAction s = read_action(a, scene, fps_);
    if (s.at < last) a.fail("at", "actions must be in time order");
    last = s.at;
    const auto index = static_cast<std::uint32_t>(k);
    if (s.what != "drag") {
      events_.push_back({s.at, index, 0});
    } else {
      if (events_.size() + s.moves + 2 > kMaxEvents)
        a.fail("drag", "the drags make more than 1e6 mouse events (their durations x fps, summed)");
      for (int i = 0; i <= s.moves + 1; ++i)
        events_.push_back({s.at + s.duration * std::min(i, s.moves) / s.moves, index, static_cast<std::uint32_t>(i)});
    }
    actions_.push_back(std::move(s));
  }
  o.finish();
  // later actions may fall inside a drag
  std::stable_sort(events_.begin(), events_.end(), [](const ScriptEvent& x, const ScriptEvent& y) { return x.at < y.at; });
}

const ScriptEvent* Script::next_due(double now) {
  if (next_ < events_.size() && events_[next_].at <= now + 1e-9) return &events_[next_++];
  return nullptr;
}

ScriptAction Script::action(const ScriptEvent& e) const {
  ScriptAction m = actions_[e.action];
  if (m.what != "drag") return m;
  const int n = m.moves, i = std::min(static_cast<int>(e.step), n);
  m.what = "mouse";
  m.name = e.step == 0 ? "press" : static_cast<int>(e.step) > n ? "release" : "move";
  m.at = e.at;
  m.x = m.x + (m.to_x - m.x) * i / n;
  m.y = m.y + (m.to_y - m.y) * i / n;
  return m;
}

FieldValue check_field(const std::string& name, const json& value, const ScriptScene& scene, const std::string& w) {
  FieldValue f;
  std::tie(f.base, f.index) = indexed(name);
  const std::string& base = f.base;
  auto index_below = [&](int n) {
    if (f.index < 0 || f.index >= n) throw InputError(w + ": index must lie in 0.." + std::to_string(n - 1));
  };
  auto word = [&](std::initializer_list<const char*> words, const std::string& list) {
    f.word = text(value, w);
    for (const char* x : words)
      if (f.word == x) return;
    throw InputError(w + ": unknown value '" + f.word + "' (" + list + ")");
  };
  if (base == "law") {
    word({"pd", "constant", "manual", "none", "csv"}, "pd, constant, none; csv if the scene has one");
    if (f.word == "csv" && !scene.has_csv) throw InputError(w + ": law 'csv' needs a scene with a torque history");
  } else if (base == "kp" || base == "kd") {
    f.number = number(value, w);
    if (f.number < 0) throw InputError(w + ": must not be negative");
  } else if (base == "frequency") {
    f.number = number(value, w);
  } else if (base == "offset" || base == "amplitude" || base == "phase" || base == "effort") {
    index_below(scene.dof);
    f.number = number(value, w);
  } else if (base == "method") {
    Method m;
    f.word = text(value, w);
    if (!parse_method(f.word, m)) throw InputError(w + ": unknown method '" + f.word + "' (" + name_list(kMethods) + ")");
  } else if (base == "integrator") {
    Integrator i;
    f.word = text(value, w);
    if (!parse_integrator(f.word, i)) throw InputError(w + ": unknown integrator '" + f.word + "' (" + name_list(kIntegrators) + ")");
  } else if (base == "dt") {
    f.number = number(value, w);
    if (!(f.number > 0 && f.number <= 0.1)) throw InputError(w + ": must lie in (0, 0.1] s");
  } else if (base == "projection" || base == "ode" || base == "follow" || base == "panel") {
    f.flag = boolean(value, w);
  } else if (base == "independent") {
    word({"adaptive", "actuated"}, "adaptive, actuated");
  } else if (base == "gravity") {
    index_below(3);
    f.number = number(value, w);
  } else if (base == "ode.stepper") {
    word({"world", "quick"}, "world, quick");
  } else if (base == "ode.erp" || base == "ode.cfm") {
    f.number = number(value, w);
    check_range(f.number, 0, 1, w, "[0, 1]");
  } else if (base == "ode.dt") {
    f.number = number(value, w);
    check_range(f.number, 0, 0.1, w, "[0, 0.1] s (0: the minimal model's dt)");
  } else if (base == "speed") {
    f.number = number(value, w);
    check_range(f.number, 1.0 / 16, 16, w, "1/16 .. 16");
  } else if (base == "plot_window") {
    f.number = number(value, w);
    check_range(f.number, 0.1, 60, w, "[0.1, 60] s");
  } else if (base == "camera.azimuth") {
    f.number = number(value, w);
    check_range(f.number, -360, 360, w, "[-360, 360] degrees");
  } else if (base == "camera.elevation") {
    f.number = number(value, w);
    check_range(f.number, -89, 89, w, "[-89, 89] degrees");
  } else if (base == "camera.distance") {
    f.number = number(value, w);
    check_range(f.number, 1e-3, 1e4, w, "[1e-3, 1e4] m");
  } else {
    throw InputError(w + ": unknown field '" + name + "' (" + kFields + ")");
  }
  if (f.index >= 0 && !(base == "offset" || base == "amplitude" || base == "phase" || base == "effort" || base == "gravity"))
    throw InputError(w + ": unknown field '" + name + "' (" + kFields + ")");
  return f;
}

}  // namespace loopsim::view
