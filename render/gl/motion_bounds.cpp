#include "render/gl/motion_bounds.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "render/gl/camera.hpp"
#include "sim/algorithm/graph_kinematics.hpp"
#include "sim/model/error.hpp"

namespace loopsim::render {

long frame_step(long k, double fps, double dt) { return std::lround(static_cast<double>(k) / fps / dt); }

Eigen::AlignedBox3d motion_bounds(Simulation& sim, const MechanismView& view, double fps, long n_frames,
                                  const Eigen::Matrix3d& basis, double wall_limit_s,
                                  const volatile std::sig_atomic_t* stop) {
  Eigen::AlignedBox3d box;
  std::vector<DrawItem> items;
  Snapshot s;
  const auto t0 = std::chrono::steady_clock::now();
  const double dt = sim.scene().solver.dt;
  try {
    const long stride = std::max(1L, n_frames / 400);
    for (long k = 0; k < n_frames && !(stop && *stop); k += stride) {
      const long target = frame_step(k, fps, dt);
      while (sim.steps() < target) sim.step();
      sim.observe(s);
      view.build(s, items);
      extend_bounds(view, items, box, basis);
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > wall_limit_s) break;
    }
  } catch (const SimulationError&) {
  }
  return box;
}

Eigen::AlignedBox3d motion_bounds(GraphSimulator& sim, const Eigen::VectorXd& tau, const GraphView& view, double fps,
                                  long n_frames, const Eigen::Matrix3d& basis, double wall_limit_s,
                                  const volatile std::sig_atomic_t* stop) {
  Eigen::AlignedBox3d box;
  std::vector<DrawItem> items;
  GraphData pose = make_graph_data(sim.mechanism());
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const long stride = std::max(1L, n_frames / 400);
    for (long k = 0; k < n_frames && !(stop && *stop); k += stride) {
      const long target = frame_step(k, fps, sim.dt());
      while (sim.steps() < target) sim.step(tau);
      graph_positions(sim.mechanism(), pose, sim.q());
      view.build(pose, items);
      extend_bounds(view, items, box, basis);
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > wall_limit_s) break;
    }
  } catch (const SimulationError&) {
  }
  return box;
}

}  // namespace loopsim::render
