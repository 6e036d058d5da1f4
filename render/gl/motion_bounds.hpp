// The box a mechanism fills over its motion, which the default camera of every
// front end frames (camera.hpp: frame_bounds): the scene run ahead of the
// frames by a second simulation, looked at on at most 400 frame instants.
#pragma once

#include <csignal>

#include <Eigen/Geometry>

#include "render/gl/graph_view.hpp"
#include "render/gl/mechanism_view.hpp"
#include "sim/step/graph_simulator.hpp"
#include "sim/step/simulation.hpp"

namespace loopsim::render {

// Frame k shows the step nearest to its instant k / fps.
long frame_step(long k, double fps, double dt);

// The box over frames 0 .. n_frames - 1 at `fps` of `sim` (fresh, at the
// scene's start; it is stepped), in the axes of `basis` (view_basis()). It
// stops early at a simulation failure (the real run reports it), after
// `wall_limit_s` seconds (a long scene: the box of its first part) or when
// *stop turns non-zero.
Eigen::AlignedBox3d motion_bounds(Simulation& sim, const MechanismView& view, double fps, long n_frames,
                                  const Eigen::Matrix3d& basis, double wall_limit_s,
                                  const volatile std::sig_atomic_t* stop = nullptr);
// The same for a graph mechanism, `sim` stepped under the held tree efforts `tau`.
Eigen::AlignedBox3d motion_bounds(GraphSimulator& sim, const Eigen::VectorXd& tau, const GraphView& view, double fps,
                                  long n_frames, const Eigen::Matrix3d& basis, double wall_limit_s,
                                  const volatile std::sig_atomic_t* stop = nullptr);

}  // namespace loopsim::render
