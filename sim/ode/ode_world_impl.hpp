// OdeWorld's inside (ode_world.hpp), shared by its two files: the ODE
// joints and the views of the mechanism's joints in the bodies' frames, and
// the world's state. ode_world_build.cpp builds the bodies and joints from
// the mechanism and the start snapshot; ode_world.cpp steps and observes.
#pragma once

#include <ode/ode.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/ode/ode_world.hpp"

namespace loopsim {
namespace ode_detail {

inline constexpr double kIntersectTol = 1e-9;  // m: axes of a universal or ball must meet within this
inline constexpr double kPerpTol = 1e-9;       // |cos| of the two universal axes

inline Eigen::Vector3d vec(const dReal* p) { return {p[0], p[1], p[2]}; }

// dInitODE2 once per process (dCloseODE at exit), for every ODE world.
void init_ode_library();

enum class Kind { Hinge, Slider, Universal, Ball };

// Pose and velocity of a body (or of the world: identity, at rest).
struct BodyFrame {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  Eigen::Vector3d point(const Eigen::Vector3d& local) const { return x + R * local; }
  Eigen::Vector3d point_velocity(const Eigen::Vector3d& world_point) const { return v + w.cross(world_point - x); }
  Eigen::Vector3d to_local(const Eigen::Vector3d& world_point) const { return R.transpose() * (world_point - x); }
};

// One ODE joint: a group of consecutive mechanism joints of one chain.
struct JointRecord {
  Kind kind = Kind::Hinge;
  dJointID id = nullptr;
  int parent = -1, child = 0;  // Snapshot body indices; parent -1 is the world
  Eigen::Vector3d a_p, a_c;    // the anchor in the parent / child body frame
  Eigen::Vector3d n_p, n_c;    // axis in the parent / child frame (universal: first / second axis)
  Eigen::Quaterniond q_rel0;   // slider: parent^-1 * child at the start
};

// Where Snapshot::joints[k] is read from: a point and an axis carried by one
// body, or (the middle axis of a ball) the cross product of its neighbours.
struct JointView {
  int body = -1;
  Eigen::Vector3d p, axis;  // in the body frame
  bool middle = false;      // axis = sign * unit(axis(k - 1) x axis(k + 1))
  double sign = 1.0;
};

}  // namespace ode_detail

struct OdeWorld::Impl {
  Scene scene;
  OdeSettings settings;
  double dt = 1e-3;
  long steps = 0;
  long steps_per_control = 1;
  dWorldID world = nullptr;
  std::vector<dBodyID> bodies;
  std::vector<double> mass;
  std::vector<Eigen::Matrix3d> inertia;  // body frame, about the centre of mass
  std::vector<ode_detail::JointRecord> joints;
  std::vector<ode_detail::JointView> views;  // chain-major, every mechanism joint
  std::vector<int> chain_end;    // per chain: index into joints of its last group
  // actuation, one per chain
  std::vector<int> act;                            // index into joints
  std::vector<double> q_start, q, qd, tau, raw;    // raw: last wrapped hinge angle
  std::vector<double> q_prev;                      // q before the step (sized once)
  double work = 0.0;

  ~Impl() {
    if (world) dWorldDestroy(world);  // destroys its bodies and joints
  }

  ode_detail::BodyFrame frame(int b) const {
    ode_detail::BodyFrame f;
    if (b < 0) return f;
    const dBodyID id = bodies[b];
    f.x = ode_detail::vec(dBodyGetPosition(id));
    const dReal* q = dBodyGetQuaternion(id);
    f.q = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    const dReal* R = dBodyGetRotation(id);  // 3x4, row-major
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) f.R(i, j) = R[4 * i + j];
    f.v = ode_detail::vec(dBodyGetLinearVel(id));
    f.w = ode_detail::vec(dBodyGetAngularVel(id));
    return f;
  }

  void read_actuated() {
    for (size_t r = 0; r < act.size(); ++r) {
      const ode_detail::JointRecord& j = joints[act[r]];
      if (j.kind == ode_detail::Kind::Hinge) {
        const double a = dJointGetHingeAngle(j.id);  // wraps at +-pi: unwrap
        q[r] += std::remainder(a - raw[r], 2.0 * M_PI);
        raw[r] = a;
        qd[r] = dJointGetHingeAngleRate(j.id);
      } else {
        q[r] = q_start[r] + dJointGetSliderPosition(j.id);
        // ODE's rate is ax . (v1 - v2) of the two centres of mass; when they
        // lie off the axis and the leg turns, the extension rate also has
        // -ax . (w2 x (c1 - c2)) (the axis turns with the bodies)
        qd[r] = dJointGetSliderPositionRate(j.id);
        if (j.parent >= 0) {
          dVector3 ax;
          dJointGetSliderAxis(j.id, ax);
          using ode_detail::vec;
          const Eigen::Vector3d c = vec(dBodyGetPosition(bodies[j.child])) - vec(dBodyGetPosition(bodies[j.parent]));
          qd[r] -= vec(ax).dot(vec(dBodyGetAngularVel(bodies[j.parent])).cross(c));
        }
      }
    }
  }

  void update_control() {
    const double t = static_cast<double>(steps) * dt;
    for (size_t r = 0; r < act.size(); ++r) tau[r] = scene.actuator.effort(static_cast<int>(r), t, q[r], qd[r]);
  }

  // The bodies and joints at the start state (ode_world_build.cpp).
  void build(const Snapshot& start);
  void add_chain(int r, int first_body, int joint_base, const Snapshot& start);
  void create_joint(ode_detail::JointRecord& rec, const ode_detail::BodyFrame& fp, const ode_detail::BodyFrame& fc,
                    const JointState& js0, const JointState& js1, const std::string& what);
  void add_views(const ode_detail::JointRecord& rec, const ode_detail::BodyFrame& fp, const ode_detail::BodyFrame& fc,
                 int j0, int j1, int joint_base, const Snapshot& start);
};

}  // namespace loopsim
