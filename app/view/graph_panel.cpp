// The panel of a graph scene's view (graph_viewer.hpp): the shared time
// controls and output buttons (view_panel.hpp), the general path's live
// numbers, and the law's gains and reference, edited through
// GraphViewer::set as a script's "set".
#include <imgui.h>

#include <cstdio>
#include <string>

#include "app/view/graph_viewer.hpp"
#include "app/view/view_panel.hpp"

namespace loopsim::view {
namespace {

void edit(GraphViewer& v, const char* label, const std::string& field, double value, float step, const char* format) {
  double x = value;
  if (ImGui::DragScalar(label, ImGuiDataType_Double, &x, step, nullptr, nullptr, format)) v.set(field, x);
}

void numbers_section(GraphViewer& v) {
  const GraphViewer::Numbers& n = v.numbers();
  const LiveStats& st = v.stats();
  const GraphMechanism& g = v.scene().mechanism.mechanism;
  ImGui::Text("t = %.4f s, %ld steps", n.t, n.steps);
  ImGui::Text("%.0f ns/step, %.0f frames/s", st.ns_per_step, st.fps);
  ImGui::Text("real-time factor %.3f (asked %g)", st.rtf, v.speed);
  if (st.behind) ImGui::TextColored(ImVec4(0.8f, 0.35f, 0.0f, 1), "the machine cannot keep up: time runs slower");
  ImGui::Text("general path, %s, dt = %g s", v.rk45() ? "rk45" : "rk4", v.scene().dt);
  ImGui::Text("%d joints, %zu loop%s, %d DOF", g.coordinates(), g.cuts.size(), g.cuts.size() == 1 ? "" : "s", n.dof);
  ImGui::Text("closure residual %.2e", n.closure);
  ImGui::Text("energy %.6f J, E0 + W %.6f J", n.energy, n.e0 + n.work);
  ImGui::Text("partition switches %ld", n.switches);
}

void law_section(GraphViewer& v) {
  const GraphLaw& a = v.law();
  const GraphMechanism& g = v.scene().mechanism.mechanism;
  const std::vector<int>& act = v.actuated();
  if (a.kind == GraphLaw::Kind::None) {
    ImGui::TextDisabled("law none: no efforts");
    return;
  }
  ImGui::TextDisabled("changes apply from the next step");
  // One field per actuated joint: `field`[i] of x, labelled with the joint's name and unit.
  auto per_joint = [&](const char* field, const Eigen::VectorXd& x, const char* revolute_unit,
                       const char* prismatic_unit, float speed, const char* format) {
    for (size_t i = 0; i < act.size(); ++i) {
      const GraphJoint& j = g.joints[act[i]];
      char label[160];
      std::snprintf(label, sizeof label, "%s [%s]", j.name.c_str(),
                    j.type == JointType::Prismatic ? prismatic_unit : revolute_unit);
      ImGui::PushID(static_cast<int>(i));
      edit(v, label, std::string(field) + "[" + std::to_string(i) + "]", act[i] < x.size() ? x[act[i]] : 0.0, speed,
           format);
      ImGui::PopID();
    }
  };
  if (a.kind == GraphLaw::Kind::Pd) {
    ImGui::Text("law pd");
    edit(v, "Kp", "kp", a.kp, 1.0f, "%.4g");
    edit(v, "Kd", "kd", a.kd, 0.1f, "%.4g");
    edit(v, "frequency [Hz]", "frequency", a.frequency, 0.01f, "%.3f");
    if (ImGui::TreeNodeEx("reference amplitude per actuated joint", ImGuiTreeNodeFlags_DefaultOpen)) {
      per_joint("amplitude", a.amplitude, "rad", "m", 0.001f, "%.4f");
      ImGui::TreePop();
    }
  } else {
    ImGui::Text("law constant");
    per_joint("effort", a.effort, "N m", "N", 0.5f, "%.3f");
  }
}

}  // namespace

void draw_panel(GraphViewer& v) {
  begin_panel(v);
  if (ImGui::CollapsingHeader("Time", ImGuiTreeNodeFlags_DefaultOpen)) time_controls(v);
  if (ImGui::CollapsingHeader("Live numbers", ImGuiTreeNodeFlags_DefaultOpen)) numbers_section(v);
  if (ImGui::CollapsingHeader("Controller", ImGuiTreeNodeFlags_DefaultOpen)) law_section(v);
  if (ImGui::CollapsingHeader("Output", ImGuiTreeNodeFlags_DefaultOpen)) output_buttons(v);
  end_panel("drag: orbit, right/middle drag: pan, wheel: zoom");
}

}  // namespace loopsim::view
