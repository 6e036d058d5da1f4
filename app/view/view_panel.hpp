// The tuning panels of loopsim view (Dear ImGui, in the window's own ImGui
// context): time controls, live numbers, the controller, for a chain scene
// also the solver and the ODE world, output. Every widget of a field changes
// the viewer the way the script's "set" action does (view_script.hpp), so
// both take the same path. The pieces every panel has are shared here.
#pragma once

namespace loopsim::view {

class ViewerBase;
class Viewer;
class GraphViewer;
void draw_panel(Viewer& v);        // a chain scene's (view_panel.cpp)
void draw_panel(GraphViewer& v);   // a graph scene's (graph_panel.cpp)

// The shared pieces: the panel's window (with a stop's message) and its
// closing hint line; pause, step, reset, speed and reset view; screenshot
// and record.
void begin_panel(const ViewerBase& v);
void end_panel(const char* hint);
void time_controls(ViewerBase& v);
void output_buttons(ViewerBase& v);

// Where the panel opens, in window coordinates: left, under the overlay's
// status box (the overlay's plots keep the right side). The default camera
// frames the mechanism in what is right of it (Viewer::default_camera).
constexpr float kPanelLeft = 12, kPanelTop = 74, kPanelWidth = 370;

}  // namespace loopsim::view
