// OdeWorld: the scene's mechanism in maximal coordinates, in the Open Dynamics
// Engine (ODE 0.16), run beside the minimal-coordinate model for comparison.
// It is built from the same mechanism description and the minimal model's own
// start state, never from a second description, and only when a comparison is
// asked for (`--compare-ode`).
//
// Bodies: one ODE body per rigid body (the platform, then every chain's bodies,
// the Snapshot order). Its origin is the centre of mass and its axes are those
// of the link that carries it, so the link-frame inertia of the mechanism file
// is the body-frame inertia ODE wants (ODE rotates it to the world,
// I_W = R I R^T, from the body pose: at the start that is the closed pose).
// No collision geometry.
//
// Joints: the joints of a chain are grouped at its massless links (a link that
// carries no body and is not the chain's last): a joint with a massless child
// link is merged with the next one. A group becomes one ODE joint:
//   one revolute                                   -> hinge
//   one prismatic                                  -> slider
//   two revolutes, axes intersecting, perpendicular -> universal
//   three revolutes, axes through one point        -> ball
// The first group of a chain attaches to the world, the last one to the
// platform body: these close the loops. Every joint is attached as
// (child, parent) and set at the minimal model's start pose, which is closed
// to round-off (ode-notes: anchors and axes are stored in the body frames when
// they are set; a world parent is 0 in second place).
//
// Drive: the scene's actuator law at the same control period, evaluated from
// this world's own actuated coordinates (hinge angle unwrapped, or slider
// position, plus the value at the start) and held in between; or, with drive
// "replay", the efforts handed in by set_effort() (the minimal model's).
//
// Observables (observe): the same Snapshot as the minimal model. closure_pos is
// the largest distance between the two anchors of any joint, each carried by
// its own body (for a slider: the anchor's distance from the slider axis);
// closure_rot the largest axis misalignment (hinge: angle between the axis as
// carried by either body; universal: departure of the two axes from 90 deg;
// slider: change of the relative orientation); closure_vel the largest
// velocity gap of the anchors. Energy and work as for the minimal model.
//
// Threads: ODE is initialised once per process (dInitODE2(0)) for the thread
// that builds the first OdeWorld; build and step every OdeWorld on that thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/model/scene.hpp"
#include "sim/model/snapshot.hpp"

namespace loopsim {

// The ODE step of a scene: s.ode.dt, or the minimal model's dt when 0. It must
// divide the control period of an actuated scene; `what` names the field or
// flag in the error.
double ode_step(const Scene& s, const std::string& what);

struct OdeJointCounts {
  int hinge = 0, slider = 0, universal = 0, ball = 0;
};

class OdeWorld {
 public:
  // scene: the scene as the minimal model holds it after assembly
  // (Simulation::scene(): actuator offsets filled); start: its first snapshot.
  OdeWorld(const Scene& scene, const Snapshot& start);
  ~OdeWorld();
  OdeWorld(const OdeWorld&) = delete;
  OdeWorld& operator=(const OdeWorld&) = delete;

  void step();  // one ODE step of dt()
  double time() const;
  long steps() const;
  double dt() const;
  // The minimal model's efforts for drive "replay", held until the next call.
  void set_effort(const std::vector<double>& tau);
  void observe(Snapshot& s) const;

  int body_count() const;
  OdeJointCounts joint_counts() const;
  // Puts body b (Snapshot order) at centre of mass x, orientation q, without
  // touching the joints: for testing the closure measure.
  void set_body_pose(int b, const Eigen::Vector3d& x, const Eigen::Quaterniond& q);

 private:
  struct Impl;
  std::unique_ptr<Impl> m_;
};

}  // namespace loopsim
