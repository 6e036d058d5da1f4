#include "app/view/view_panel.hpp"

#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "app/view/view_script.hpp"
#include "app/view/viewer.hpp"
#include "sim/model/error.hpp"

namespace loopsim::view {
namespace {

// ImGui's widgets edit a copy; a change goes through set_field like a script's "set".
void set(Viewer& v, const std::string& name, const nlohmann::json& value) {
  try {
    set_field(v, name, value, "panel");
  } catch (const InputError& e) {
    std::fprintf(stderr, "loopsim view: %s\n", e.what());
  }
}

bool drag_double(const char* label, double value, double& out, float speed, const char* format) {
  out = value;
  return ImGui::DragScalar(label, ImGuiDataType_Double, &out, speed, nullptr, nullptr, format);
}

void combo(Viewer& v, const char* label, const std::string& field, const std::string& current,
           const std::vector<const char*>& choices) {
  if (!ImGui::BeginCombo(label, current.c_str())) return;
  for (const char* c : choices)
    if (ImGui::Selectable(c, current == c)) set(v, field, c);
  ImGui::EndCombo();
}
void combo(Viewer& v, const char* label, const std::string& field, const std::string& current,
           std::initializer_list<const char*> choices) {
  combo(v, label, field, current, std::vector<const char*>(choices));
}

bool prismatic(const Scene& s, int i) {
  const ChainDesc& c = s.mechanism.chains[i];
  return c.joints[c.actuated_index()].type == JointType::Prismatic;
}

void time_section(Viewer& v) {
  time_controls(v);
  ImGui::Checkbox("follow the platform (f)", &v.follow);
  double w;
  if (drag_double("plot window [s]", v.plot_window, w, 0.05f, "%.2f")) set(v, "plot_window", w);
}

void numbers_section(Viewer& v) {
  const LiveStats& st = v.stats();
  const Snapshot& s = v.snapshot();
  ImGui::Text("t = %.4f s, %ld steps", s.t, v.sim().steps());
  ImGui::Text("%.0f ns/step, %.0f frames/s", st.ns_per_step, st.fps);
  ImGui::Text("real-time factor %.3f (asked %g)", st.rtf, v.speed);
  if (st.behind) ImGui::TextColored(ImVec4(0.8f, 0.35f, 0.0f, 1), "the machine cannot keep up: time runs slower");
  ImGui::Text("closure residual %.2e m", s.closure_pos);
  ImGui::Text("energy %.6f J, E0 + W %.6f J", s.energy, v.e0() + s.work);
  ImGui::Text("rcond: chains %.2e, mechanism %.2e", st.rcond_chain, st.rcond_mech);
  ImGui::Text("ICTM fallbacks %ld, partition switches %ld", st.fallbacks, st.switches);
}

void law_section(Viewer& v) {
  const ActuatorLaw& a = v.tuned.actuator;
  const int n = v.sim().dof();
  const char* kind = a.kind == ActuatorLaw::Kind::Pd ? "pd" : a.kind == ActuatorLaw::Kind::Constant ? "manual"
                     : a.kind == ActuatorLaw::Kind::Csv ? "csv" : "none";
  if (a.csv_t.empty()) combo(v, "law", "law", kind, {"pd", "manual", "none"});
  else combo(v, "law", "law", kind, {"pd", "manual", "none", "csv"});
  ImGui::TextDisabled("changes apply from the next control instant");
  double x;
  if (a.kind == ActuatorLaw::Kind::Pd) {
    if (drag_double("Kp", a.kp, x, 1.0f, "%.4g")) set(v, "kp", std::max(0.0, x));
    if (drag_double("Kd", a.kd, x, 0.1f, "%.4g")) set(v, "kd", std::max(0.0, x));
    if (drag_double("frequency [Hz]", a.frequency, x, 0.01f, "%.3f")) set(v, "frequency", x);
    if (ImGui::TreeNode("reference per actuator")) {
      for (int i = 0; i < n; ++i) {
      ImGui::PushID(i);
      const char* u = prismatic(v.tuned, i) ? "m" : "rad";
      ImGui::Text("%s", v.tuned.mechanism.chains[i].name.c_str());
      char label[48];
      std::snprintf(label, sizeof label, "offset [%s]", u);
      if (drag_double(label, a.offset.empty() ? 0.0 : a.offset[i], x, 0.001f, "%.4f")) set(v, "offset[" + std::to_string(i) + "]", x);
      std::snprintf(label, sizeof label, "amplitude [%s]", u);
      if (drag_double(label, a.amplitude.empty() ? 0.0 : a.amplitude[i], x, 0.001f, "%.4f")) set(v, "amplitude[" + std::to_string(i) + "]", x);
      if (drag_double("phase [rad]", a.phase.empty() ? 0.0 : a.phase[i], x, 0.01f, "%.3f")) set(v, "phase[" + std::to_string(i) + "]", x);
      ImGui::PopID();
      }
      ImGui::TreePop();
    }
  } else if (a.kind == ActuatorLaw::Kind::Constant) {
    for (int i = 0; i < n; ++i) {
      char label[96];
      std::snprintf(label, sizeof label, "%s [%s]", v.tuned.mechanism.chains[i].name.c_str(), prismatic(v.tuned, i) ? "N" : "N m");
      if (drag_double(label, a.constant.empty() ? 0.0 : a.constant[i], x, 0.5f, "%.3f")) set(v, "effort[" + std::to_string(i) + "]", x);
    }
  }
}

void solver_section(Viewer& v) {
  const Scene& s = v.tuned;
  std::vector<const char*> methods, integrators;
  for (const auto& m : kMethods) methods.push_back(m.name);
  combo(v, "method", "method", method_name(s.solver.method), methods);
  for (const auto& i : kIntegrators) integrators.push_back(i.name);
  if (ImGui::BeginCombo("integrator", integrator_name(s.solver.integrator))) {
    for (const char* c : integrators)
      if (ImGui::Selectable(c, std::string(integrator_name(s.solver.integrator)) == c)) set(v, "integrator", c);
    ImGui::EndCombo();
  }
  double x;
  if (drag_double("dt [s]", s.solver.dt, x, 1e-5f, "%.6f")) set(v, "dt", x);
  bool b = s.solver.projection;
  if (ImGui::Checkbox("projection", &b)) set(v, "projection", b);
  combo(v, "independent", "independent", s.solver.adaptive_partition ? "adaptive" : "actuated", {"adaptive", "actuated"});
  for (int i = 0; i < 3; ++i) {
    const char* label[] = {"gravity x [m/s^2]", "gravity y [m/s^2]", "gravity z [m/s^2]"};
    if (drag_double(label[i], s.gravity[i], x, 0.05f, "%.3f")) set(v, "gravity[" + std::to_string(i) + "]", x);
  }
  b = v.ode_on;
  if (ImGui::Checkbox("ODE world (ghost)", &b)) set(v, "ode", b);
  if (v.ode_on) {
    combo(v, "ODE stepper", "ode.stepper", ode_stepper_name(s.ode.stepper), {"world", "quick"});
    if (drag_double("ERP", s.ode.erp, x, 0.005f, "%.3f")) set(v, "ode.erp", std::clamp(x, 0.0, 1.0));
    if (drag_double("CFM", s.ode.cfm, x, 1e-9f, "%.2e")) set(v, "ode.cfm", std::clamp(x, 0.0, 1.0));
    if (drag_double("ODE dt [s] (0: dt)", s.ode.dt, x, 1e-5f, "%.6f")) set(v, "ode.dt", std::clamp(x, 0.0, 0.1));
  }
  const std::string why = v.restart_reason();
  if (!why.empty()) {
    ImGui::TextColored(ImVec4(0.75f, 0.3f, 0.0f, 1), "needs a restart: %s", why.c_str());
    if (ImGui::Button("Restart with these settings")) v.restart();
  }
}

}  // namespace

void time_controls(ViewerBase& v) {
  if (ImGui::Button(v.paused ? "Resume (space)" : "Pause (space)")) v.key(32, 0);
  ImGui::SameLine();
  if (ImGui::Button("Step (right)") && v.paused) v.step_one_period();
  ImGui::SameLine();
  if (ImGui::Button("Reset (backspace)")) v.restart();
  ImGui::Text("speed x%g", v.speed);
  ImGui::SameLine();
  if (ImGui::SmallButton("slower [")) v.set_speed(std::max(1.0 / 16, v.speed / 2));
  ImGui::SameLine();
  if (ImGui::SmallButton("faster ]")) v.set_speed(std::min(16.0, v.speed * 2));
  ImGui::SameLine();
  if (ImGui::SmallButton("reset view (r)")) v.reset_camera();
}

void begin_panel(const ViewerBase& v) {
  ImGui::SetNextWindowPos(ImVec2(kPanelLeft, kPanelTop), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(kPanelWidth, 0),
                                      ImVec2(kPanelWidth, std::max(200.0f, ImGui::GetIO().DisplaySize.y - 90)));
  ImGui::SetNextWindowBgAlpha(0.92f);
  ImGui::Begin("loopsim view  (tab hides)", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  if (v.stopped()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.75f, 0.05f, 0.05f, 1));
    ImGui::TextWrapped("Simulation stopped: %s", v.stop_message().c_str());
    ImGui::PopStyleColor();
    ImGui::TextWrapped("Backspace (or Reset) starts again from the scene's start.");
  }
}

void end_panel(const char* hint) {
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  ImGui::TextWrapped("%s", hint);
  ImGui::PopStyleColor();
  ImGui::End();
}

void draw_panel(Viewer& v) {
  begin_panel(v);
  if (ImGui::CollapsingHeader("Time", ImGuiTreeNodeFlags_DefaultOpen)) time_section(v);
  if (ImGui::CollapsingHeader("Live numbers", ImGuiTreeNodeFlags_DefaultOpen)) numbers_section(v);
  if (ImGui::CollapsingHeader("Controller", ImGuiTreeNodeFlags_DefaultOpen)) law_section(v);
  if (ImGui::CollapsingHeader("Solver and ODE world")) solver_section(v);
  if (ImGui::CollapsingHeader("Output", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (ImGui::Button("Save scene (ctrl+s)")) v.save_scene("");
    ImGui::SameLine();
    output_buttons(v);
  }
  end_panel("drag: orbit, right/middle drag: pan, wheel: zoom, ctrl+drag: pull the platform");
}

void output_buttons(ViewerBase& v) {
  if (ImGui::Button("Screenshot (p)")) v.screenshot("");
  ImGui::SameLine();
  if (ImGui::Button(v.recording() ? "Stop recording (v)" : "Record (v)")) v.toggle_record("");
  if (!v.last_message().empty()) ImGui::TextWrapped("%s", v.last_message().c_str());
}

}  // namespace loopsim::view
