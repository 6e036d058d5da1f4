// GraphOdeWorld: a graph mechanism (sim/model/graph_mechanism.hpp) in maximal
// coordinates, in the Open Dynamics Engine (ODE 0.16), run beside the general
// path's GraphSimulator for comparison (`loopsim simulate GRAPH_SCENE
// --compare-ode`). It is built from the same GraphMechanism and the general
// path's closed state (GraphSimulator::q() and observe().qd), only when a
// comparison is asked for.
//
// Bodies: one ODE body per non-ground body, except the massless crosses of
// a universal or spherical joint (below). ODE wants the body origin at the
// centre of mass, so the ODE body sits at p + R com with the body frame's
// axes, and the inertia about the COM in the body frame is the one ODE wants.
// ODE needs a positive mass and a positive definite inertia: any other
// massless body (or one whose inertia is singular) gets a stand-in, kStandIn
// times the mechanism's largest mass and largest principal moment
// (stand_in_bodies() counts them); the general path treats it as massless,
// so the two differ by a relative kStandIn there. No collision geometry.
//
// Joints, each attached as (child, parent), the ground as 0 in second place
// (attached world first, ODE reverses the joint's efforts), and set at the
// closed start pose (anchors and axes are stored in the body frames then):
//   tree revolute  -> hinge at the joint origin, about the joint axis
//   tree prismatic -> slider along the joint axis
//   tree revolutes in a row through massless crosses (no mass, no inertia,
//   on no cut, the parent of that one revolute only) whose axes meet in one
//   point at the start, up to a body with mass:
//     two, perpendicular         -> universal between the outer bodies
//     three, independent axes    -> ball between the outer bodies at the point
//   cut Point      -> ball at frame a's origin
//   cut Revolute   -> hinge about z_a; where its three rows out of the plane
//                     normal to z_a (d . z_a and the two tilts) add nothing
//                     to the closure's rank at the start (a planar loop:
//                     the four-bar, the five-bar, the T3 arm's
//                     parallelogram), a pin in the plane instead: two
//                     distance rows (dDBall) from frame a's origin to the
//                     points kPinLever along x_a and y_a from it on the other
//                     body, to first order d . x_a and d . y_a. ODE then has
//                     no redundant rows there: with them its direct solver's
//                     answer depends on CFM wherever the loop drifts out of
//                     its plane (a loop that turns with the waist)
//   cut Universal  -> universal: z_a and z_b, set exactly perpendicular
//   cut Prismatic  -> slider along z_a
//   cut Weld       -> fixed
//   cut Planar3    -> fixed. A Planar3 cut holds x, y and the turn about z_a;
//                     its other three rows (z, the tilts) hold for every
//                     motion of a planar mechanism, so a fixed joint is the
//                     same closure with three redundant rows, which ODE's
//                     direct solver takes with CFM > 0 (the motion never
//                     leaves the plane). A hinge about z would leave the turn
//                     free: a different mechanism. Where the fixed joint's
//                     rank at the start exceeds the cut's (the mechanism is
//                     not planar about z_a), it is refused naming the cut.
//
// Efforts: one per tree joint, held (dJointAddHingeTorque, dJointAddSliderForce
// before every step: the generalized force of the joint; ODE's slider force
// carries its torque compensation, so it does no work on the relative turn).
// A universal's or ball's efforts tau are the torque T on the outer body (-T
// on the inner one) with N^T T = tau, N the joints' world axes.
//
// Readback, from the body poses after every step: first the crosses' poses
// from the outer bodies (a universal's first angle turns its second axis onto
// where the outer body has it; a ball's second angle from n1 . n3, of two
// branches the one nearest the last readback, then its first), then each tree
// joint's coordinate (the turn of the child about the joint axis relative to
// the parent's joint frame, unwrapped across +-pi, or the slide along the
// axis) and rate (a group's from the outer body's angular velocity relative
// to the inner one's, along its axes); the
// closure residual, the largest of every cut's rows (graph_constraints.hpp, as
// the general path's closure) and every tree joint's own gap (anchor offset in
// m, axis misalignment or relative turn in rad), which ODE only holds to its
// step's drift; the energy.
//
// Threads: as OdeWorld (ode_world.hpp): build and step on one thread.
#pragma once

#include <memory>

#include <Eigen/Core>

#include "sim/model/graph_mechanism.hpp"
#include "sim/model/ode_settings.hpp"

namespace loopsim {

struct GraphOdeJointCounts {
  int hinge = 0, slider = 0, universal = 0, ball = 0, fixed = 0;
  int distance = 0;  // dDBall rows: two per pin in the plane
};

class GraphOdeWorld {
 public:
  static constexpr double kStandIn = 1e-6;

  // q: a closed pose (every tree coordinate), qd: closed rates (A qd = 0);
  // dt: the ODE step; settings.dt and settings.drive are not read here (the
  // efforts are held). InputError names the body or cut ODE cannot take.
  GraphOdeWorld(const GraphMechanism& g, const Eigen::Vector3d& gravity, const Eigen::VectorXd& q,
                const Eigen::VectorXd& qd, double dt, const OdeSettings& settings = {});
  ~GraphOdeWorld();
  GraphOdeWorld(const GraphOdeWorld&) = delete;
  GraphOdeWorld& operator=(const GraphOdeWorld&) = delete;

  // One effort per tree joint (N m or N), held until set again.
  void set_efforts(const Eigen::VectorXd& tau);
  // One ODE step of dt(); SimulationError where the state is not finite.
  void step();

  double time() const;
  long steps() const;
  double dt() const;
  const Eigen::VectorXd& q() const;  // every tree joint's coordinate, rad or m
  Eigen::VectorXd qd() const;        // and its rate, rad/s or m/s
  double closure() const;            // largest residual (above), m or rad
  double energy() const;             // kinetic + potential of the real masses, J

  int body_count() const;
  GraphOdeJointCounts joint_counts() const;
  int stand_in_bodies() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_;
};

}  // namespace loopsim
