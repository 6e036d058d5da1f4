#include "app/view/graph_viewer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "app/cli.hpp"
#include "app/interrupt.hpp"
#include "app/view/view_panel.hpp"
#include "render/gl/camera.hpp"
#include "render/gl/graph_view.hpp"
#include "render/gl/motion_bounds.hpp"
#include "sim/io/output_file.hpp"
#include "sim/model/error.hpp"
#include "sim/step/graph_actuator_law.hpp"
#include "sim/step/graph_range_check.hpp"
#include "app/graph_scene_start.hpp"

namespace loopsim::view {
namespace {

const char* kGraphFields[] = {"kp",    "kd",    "frequency",      "amplitude",        "phase",          "offset",
                              "effort", "speed", "camera.azimuth", "camera.elevation", "camera.distance", "panel"};

bool graph_field(const std::string& base) {
  return std::find_if(std::begin(kGraphFields), std::end(kGraphFields),
                      [&](const char* f) { return base == f; }) != std::end(kGraphFields);
}

}  // namespace

GraphViewer::GraphViewer(const ViewOptions& o) : ViewerBase(o) {
  cli::refuse_chain_solver_flags(o.solver);
  cli::refuse_graph_ode_flags(o.ode, "view");
  if (!o.csv.empty()) throw InputError("--csv: view writes no trajectory of a graph scene (loopsim simulate writes it)");
  scene_ = load_graph_scene(o.scene_file);
  cli::apply_graph_solver_flags(o.solver, scene_);
  const GraphMechanism& g = scene_.mechanism.mechanism;
  for (int j = 0; j < g.coordinates(); ++j)
    if (g.joints[j].actuated) actuated_.push_back(j);
  // the scene, the first state and the whole script before the window: bad
  // input is exit 2 without a flash of a window
  sim_ = start_graph_simulator(scene_);
  home_ = sim_->q();
  if (!o.script.empty()) {
    script_ = std::make_unique<Script>(o.script, ScriptScene{static_cast<int>(actuated_.size()), false});
    check_script();
  }
  open_window("loopsim view - " + scene_.name);
  start(true);
  home_camera_ = draw_->camera();
}

GraphViewer::~GraphViewer() = default;

void GraphViewer::check_script() const {
  for (const ScriptEvent& e : script_->events()) {
    const ScriptAction a = script_->action(e);
    const std::string where = opt_.script + ": field 'actions[" + std::to_string(e.action) + "]." + a.what + "'";
    if (a.what == "save") throw InputError(where + ": a graph scene's view saves no scene");
    if (a.what == "set" && !graph_field(a.field.base)) {
      std::string list;
      for (const char* f : kGraphFields) list += std::string(list.empty() ? "" : " ") + f;
      throw InputError(where + ": '" + a.name + "' is not a field of a graph scene's view (" + list + ")");
    }
  }
}

bool GraphViewer::rk45() const { return sim_->rk45(); }

double GraphViewer::sim_time() const { return sim_->time(); }

// A run from the scene's start under the tuned law; the first from the
// simulator the constructor checked.
void GraphViewer::start(bool first) {
  if (!first) sim_ = start_graph_simulator(scene_);
  const GraphMechanism& g = sim_->mechanism();
  ranges_ = std::make_unique<GraphRangeCheck>(scene_.limits);
  clear_stop();
  message_.clear();
  numbers_ = Numbers{};
  observe();  // before the law's first evaluation, as simulate
  numbers_.e0 = numbers_.energy;
  efforts_ = std::make_unique<GraphEfforts>(g, scene_.law, home_, sim_->data().dof);
  tau_ = Eigen::VectorXd::Zero(g.coordinates());
  try {
    tau_ = efforts_->evaluate(*sim_);
  } catch (const SimulationError& e) {
    on_stop(e.what());
  }
  if (!draw_) {
    window_->make_current();
    int fw = opt_.width, fh = opt_.height;
    window_->framebuffer_size(fw, fh);
    CameraSettings cs;  // a graph scene has no "render" section
    if (opt_.camera_given) cli::apply_camera_flag(opt_.camera, cs);
    const render::GraphView probe(g, home_);
    render::Camera cam = render::make_camera(probe, cs);
    const RenderSettings rs;  // status line and joint key, no plots (as render draws it)
    if (!cs.target || !cs.distance) {  // the box of the first seconds (at most 1 s of wall time ahead)
      Eigen::AlignedBox3d box;
      try {
        std::unique_ptr<GraphSimulator> ahead = start_graph_simulator(scene_);
        GraphEfforts law(g, scene_.law, ahead->q(), ahead->data().dof);
        const double fps = 60.0;
        const long n_frames = static_cast<long>(std::min(scene_.duration, 1e4) * fps) + 1;
        box = render::motion_bounds(*ahead, law, probe, fps, n_frames, render::view_basis(cam), 1.0, &g_interrupted);
      } catch (const SimulationError&) {  // the run itself stops and says why
      }
      cam = frame_beside_panel(probe, cs, rs, box, fw, fh);
    }
    draw_ = std::make_unique<render::FrameDraw>(g, home_, rs, cam, std::max(16, fw), std::max(16, fh), opt_.msaa4,
                                                true);
    pose_ = std::make_unique<GraphData>(make_graph_data(g));
  }
  overlay_.title = scene_.name + "  -  " + g.name;
  step_seconds_ = 0;
  step_count_ = 0;
  re_anchor();
}

void GraphViewer::restart() { start(false); }

void GraphViewer::save_scene(const std::string&) {
  message_ = "a graph scene's view saves no scene";
  std::fprintf(stderr, "loopsim view: %s\n", message_.c_str());
}

// Held efforts over the step, the work they do, the range check, and the
// next step's efforts at the new state: simulate's loop.
void GraphViewer::step_once() {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    q_before_ = sim_->q();
    sim_->step(tau_);
    ranges_->after_step(*sim_);
    numbers_.work += tau_.dot(sim_->q() - q_before_);  // held efforts: exact over the step
    tau_ = efforts_->evaluate(*sim_);
  } catch (const SimulationError& e) {
    on_stop(e.what());
    return;
  }
  step_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++step_count_;
}

void GraphViewer::step_one_period() {
  if (stopped()) return;
  step_once();
  re_anchor();
}

void GraphViewer::observe() {
  const GraphSimulator::Observation o = sim_->observe();
  numbers_.t = sim_->time();
  numbers_.energy = o.energy;
  numbers_.closure = o.closure;
  numbers_.steps = sim_->steps();
  numbers_.switches = sim_->partition_switches();
  numbers_.dof = sim_->data().dof;
}

void GraphViewer::frame_stats(double) {
  observe();
  stats_.switches = numbers_.switches;
}

void GraphViewer::law_changed() {
  if (stopped()) return;  // the next start takes the tuned law
  efforts_ = std::make_unique<GraphEfforts>(sim_->mechanism(), scene_.law, home_, sim_->data().dof);
  try {
    tau_ = efforts_->evaluate(*sim_);  // held from now
  } catch (const SimulationError& e) {
    on_stop(e.what());
  }
}

void GraphViewer::set(const std::string& name, double value) {
  try {
    const ScriptScene ss{static_cast<int>(actuated_.size()), false};
    apply_set(check_field(name, value, ss, "panel: field '" + name + "'"));
  } catch (const InputError& e) {
    std::fprintf(stderr, "loopsim view: %s\n", e.what());
  }
}

void GraphViewer::apply_set(const FieldValue& f) {
  const std::string& b = f.base;
  GraphLaw& law = scene_.law;
  const int n = sim_->mechanism().coordinates();
  auto slot = [&](Eigen::VectorXd& v, double fill) -> double& {
    if (v.size() != n) v = Eigen::VectorXd::Constant(n, fill);
    return v[actuated_[f.index]];
  };
  if (b == "kp") law.kp = f.number;
  else if (b == "kd") law.kd = f.number;
  else if (b == "frequency") law.frequency = f.number;
  else if (b == "amplitude") slot(law.amplitude, 0.0) = f.number;
  else if (b == "phase") slot(law.phase, 0.0) = f.number;
  else if (b == "offset") slot(law.offset, std::numeric_limits<double>::quiet_NaN()) = f.number;  // NaN: home
  else if (b == "effort") slot(law.effort, 0.0) = f.number;
  else {
    if (b == "speed") set_speed(f.number);
    else if (b == "panel") show_panel = f.flag;
    else if (b == "camera.azimuth") camera().azimuth_deg = f.number;
    else if (b == "camera.elevation") camera().elevation_deg = f.number;
    else if (b == "camera.distance") camera().distance = f.number;
    return;
  }
  law_changed();
}

void GraphViewer::draw_panel() { view::draw_panel(*this); }

void GraphViewer::draw_frame() {
  int fw, fh;
  window_->framebuffer_size(fw, fh);
  if (fw < 16 || fh < 16) return;  // minimised
  draw_->resize(fw, fh);
  draw_->graph_view().build(sim_->q(), *pose_, items_);
  overlay_.status = render::graph_status_text(sim_->time(), sim_->rk45(), scene_.dt, stats_.ns_per_step) + status_tail();
  draw_->draw(items_, &overlay_, 0);
}

// After the frame's steps, like a screenshot: the state the frame shows.
void GraphViewer::dump_state(const std::string& path) {
  const Numbers& m = numbers_;
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "{\"t\": %.17g, \"steps\": %ld, \"paused\": %s, \"energy\": %.17g, \"e0\": %.17g, \"work\": %.17g, "
                "\"closure\": %.17g, \"dof\": %d, \"partition_switches\": %ld, \"speed\": %.17g, \"stopped\": %s, "
                "\"fps\": %.4g, \"rtf\": %.4g, \"ns_per_step\": %.4g, \"behind\": %s",
                m.t, m.steps, paused ? "true" : "false", m.energy, m.e0, m.work, m.closure, m.dof, m.switches, speed,
                stopped() ? "true" : "false", stats_.fps, stats_.rtf, stats_.ns_per_step,
                stats_.behind ? "true" : "false");
  std::string text(buf);
  auto list = [&](const char* name, const Eigen::VectorXd& v, const std::vector<int>* only) {
    text += std::string(", \"") + name + "\": [";
    const int k = only ? static_cast<int>(only->size()) : static_cast<int>(v.size());
    for (int i = 0; i < k; ++i) {
      std::snprintf(buf, sizeof buf, "%s%.17g", i ? ", " : "", v[only ? (*only)[i] : i]);
      text += buf;
    }
    text += "]";
  };
  list("q", sim_->q(), nullptr);
  list("tau", tau_, &actuated_);  // the efforts held now, per actuated joint
  // the moving bodies' origins (the frame's poses)
  write_dump(std::move(text), std::vector<Eigen::Vector3d>(pose_->p.begin() + 1, pose_->p.end()), path);
}

std::string GraphViewer::finish_run() {
  if (const std::string w = ranges_->warning(); !w.empty()) std::fprintf(stderr, "loopsim view: %s\n", w.c_str());
  return "";
}

}  // namespace loopsim::view
