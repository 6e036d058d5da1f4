// A plain snapshot of one instant of a simulation, for output and rendering:
// no GL, no Eigen types beyond vectors and quaternions. The minimal model fills
// it (Simulation::observe); the ODE world fills the same type.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/model/mechanism.hpp"

namespace loopsim {

struct BodyState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // centre of mass, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // velocity of the centre of mass, world
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  // angular velocity, world
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // orientation of the body frame
};

struct JointState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();     // a point on the axis (the joint frame origin)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  JointType type = JointType::Revolute;
  bool actuated = false;
};

struct Snapshot {
  double t = 0.0;
  std::vector<double> q_a, qd_a, tau_a;  // actuated coordinates, rates, applied efforts
  std::vector<BodyState> bodies;         // platform first, then every chain's bodies
  std::vector<JointState> joints;        // chain-major, N_L x N_j
  std::vector<Eigen::Vector3d> chain_ends;  // each chain's platform attachment point, world
  double closure_pos = 0.0;  // largest gap at a cut joint, m
  double closure_rot = 0.0;  // largest platform orientation mismatch between chains, rad
  double closure_vel = 0.0;  // largest velocity gap at a cut joint, m/s
  double energy = 0.0;       // kinetic + potential, J
  double work = 0.0;         // actuator work since t = 0, J (sum of tau_k . dq)
};

}  // namespace loopsim
