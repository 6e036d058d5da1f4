// The tuning panel of loopsim view (Dear ImGui, in the window's own ImGui
// context): time controls, live numbers, the controller, the solver and the
// ODE world, output. Every widget changes the Viewer the way the script's
// "set" action does (view_script.hpp), so both take the same path.
#pragma once

namespace loopsim::view {

class Viewer;
void draw_panel(Viewer& v);

// Where the panel opens, in window coordinates: left, under the overlay's
// status box (the overlay's plots keep the right side). The default camera
// frames the mechanism in what is right of it (Viewer::default_camera).
constexpr float kPanelLeft = 12, kPanelTop = 74, kPanelWidth = 370;

}  // namespace loopsim::view
