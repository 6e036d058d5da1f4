// The tuning panel of loopsim view (Dear ImGui, in the window's own ImGui
// context): time controls, live numbers, the controller, the solver and the
// ODE world, output. Every widget changes the Viewer the way the script's
// "set" action does (view_script.hpp), so both take the same path.
#pragma once

namespace loopsim::view {

class Viewer;
void draw_panel(Viewer& v);

}  // namespace loopsim::view
