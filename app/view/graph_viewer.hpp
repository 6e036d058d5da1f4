// loopsim view on a graph scene (sim/io/graph_scene.hpp, any topology): the
// GraphSimulator under the scene's law (GraphEfforts, evaluated after every
// step for the next one and held over it, as simulate and render step it),
// in real time on the clock of every window (viewer_base.hpp), drawn by
// render's graph drawing (GraphView through FrameDraw) with render's status
// line and joint key, and the panel of graph_panel.cpp.
//
// The script's fields of a graph scene are the law's (kp, kd, frequency,
// amplitude[i], phase[i], offset[i] of a pd law, effort[i] of a constant
// one, i the i-th actuated joint in tree order), speed, panel and the
// camera's; a change of the law applies from the next step. The other fields
// and "save" are refused before the window opens (InputError, exit 2).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "app/view/viewer_base.hpp"
#include "sim/io/graph_scene.hpp"

namespace loopsim {
class GraphSimulator;
class GraphEfforts;
class GraphRangeCheck;
struct GraphData;
}  // namespace loopsim

namespace loopsim::view {

class GraphViewer : public ViewerBase {
 public:
  explicit GraphViewer(const ViewOptions& options);
  ~GraphViewer() override;

  void restart() override;  // from the scene's start, under the tuned law
  void step_one_period() override;  // one step (the law is evaluated every step)
  void save_scene(const std::string& path) override;  // not for a graph scene: says so

  // --- what the panel shows and edits
  struct Numbers {
    double t = 0, energy = 0, e0 = 0, work = 0, closure = 0;  // s, J, J, J, m or rad
    long steps = 0, switches = 0;
    int dof = 0;
  };
  const Numbers& numbers() const { return numbers_; }
  const GraphScene& scene() const { return scene_; }
  const GraphLaw& law() const { return scene_.law; }  // the tuned law (the next start's too)
  const std::vector<int>& actuated() const { return actuated_; }  // tree joints, in order
  bool rk45() const;
  // A field by name, checked as a script's "set" and applied; errors on stderr.
  void set(const std::string& name, double value);

 private:
  void start(bool first);
  void law_changed();
  double sim_time() const override;
  double step_dt() const override { return scene_.dt; }
  void step_once() override;
  void frame_stats(double now) override;
  void observe();
  void draw_panel() override;
  void draw_frame() override;
  void apply_set(const FieldValue& f) override;
  void dump_state(const std::string& path) override;  // time, steps, energy, E0, work, closure, q, tau
  const std::string& scene_name() const override { return scene_.name; }
  std::string finish_run() override;
  void check_script() const;  // the fields and actions a graph scene takes

  GraphScene scene_;
  std::vector<int> actuated_;
  std::unique_ptr<GraphSimulator> sim_;
  std::unique_ptr<GraphEfforts> efforts_;
  std::unique_ptr<GraphRangeCheck> ranges_;
  std::unique_ptr<GraphData> pose_;  // the body poses drawn
  Eigen::VectorXd home_, tau_, q_before_;
  std::vector<render::DrawItem> items_;
  render::OverlayFrame overlay_;
  Numbers numbers_;
};

}  // namespace loopsim::view
